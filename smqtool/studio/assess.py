"""The one place the studio gets a design's ``check-design`` figures from (an adapter).

:func:`design_figures` returns the scalar figures of ``check-design --json``
(:meth:`smqtool.wrenchset.assessment.DesignAssessment.figures`) for every name
of :data:`~smqtool.studio.metrics.CHECK_METRICS`, None where a figure does not
exist for the design (the hovering figures of a design that cannot hover).
The hover allocation uses the fast exact allocator (``hover="fast"``), the
studio's hot path; the capability figures do not depend on it.
"""

from __future__ import annotations

from smqtool.io.loader import Design
from smqtool.studio.metrics import CHECK_METRICS
from smqtool.wrenchset.assessment import assess_design

__all__ = ["design_figures"]


def design_figures(design: Design) -> dict[str, float | bool | None]:
    """Every scalar figure of ``check-design --json`` for ``design``, by dotted key (None: not defined)."""
    figs = assess_design(design, hover="fast").figures()
    return {name: figs.get(name) for name in CHECK_METRICS}
