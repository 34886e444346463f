"""``--require "FIGURE<op>VALUE"``: the thresholds of every command (:mod:`smqtool.report.documents.requirements`)."""

from __future__ import annotations

from smqtool.registry import OPERATORS, Threshold, flatten
from smqtool.report.documents.requirements import (
    check_requirements,
    is_threshold,
    parse_requirement,
    parse_requirements,
    split_requirements,
)

__all__ = ["OPERATORS", "Threshold", "check_requirements", "flatten_figures", "is_threshold", "parse_requirement",
           "parse_requirements", "split_requirements"]  # fmt: skip

#: The one flattener of JSON documents (lists by index), under its earlier name here.
flatten_figures = flatten
