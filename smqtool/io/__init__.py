"""The file layer for every format: the only layer that reads or writes YAML and CSV.

Design files are read into a :class:`Design` here (:mod:`~smqtool.io.loader`); task, scenario,
uncertainty and sweep files are found by path or name (:mod:`~smqtool.io.locate`,
:mod:`~smqtool.io.sweep_file`) and parsed as strict YAML, and the layer that owns each spec builds it
from that mapping with the field readers of :mod:`~smqtool.io.schema`. CSV text is formatted and
parsed in :mod:`~smqtool.io.tables` alone (the sweep tables of :mod:`~smqtool.io.sweep_table` go
through it); design files are written by :mod:`~smqtool.io.design_writer`.
"""

from smqtool.io.loader import (
    Design,
    ReferenceFigure,
    bundled_designs,
    load_design,
    resolve_design_path,
)

__all__ = ["Design", "ReferenceFigure", "bundled_designs", "load_design", "resolve_design_path"]
