"""The package-level names of ``smqtool.wrenchset`` are the functions, whatever was imported before."""

from __future__ import annotations

import importlib

import smqtool.wrenchset as ws


def test_lazy_names_are_functions_even_after_their_modules_were_imported():
    for name, module in ws._LAZY.items():
        importlib.import_module(f"smqtool.wrenchset.{module}")  # what any other caller may have done first
        value = getattr(ws, name)
        assert not hasattr(value, "__path__") and type(value).__name__ != "module", name
        assert value is getattr(importlib.import_module(f"smqtool.wrenchset.{module}"), name)
