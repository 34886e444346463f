"""Design files: YAML schema and loading (the only layer that knows YAML)."""

from smqtool.io.loader import (
    Design,
    ReferenceFigure,
    bundled_designs,
    load_design,
    resolve_design_path,
)

__all__ = ["Design", "ReferenceFigure", "bundled_designs", "load_design", "resolve_design_path"]
