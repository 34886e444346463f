"""Shared test fixtures and helpers."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# The suite runs on a cold numba cache in CI: the first-run compile notice would add a stderr line to
# whichever subprocess compiles first. tests/test_jit.py and tests/cli/test_lazy_commands.py turn it on.
os.environ["SMQTOOL_COMPILE_NOTICE"] = "0"
