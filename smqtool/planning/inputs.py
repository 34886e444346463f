"""The inputs of ``smqtool plan``: the design, the route and the optional uncertainty set, loaded and checked."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from smqtool.io.loader import Design, load_design
from smqtool.planning.plan import check_supported
from smqtool.planning.route import RouteSpec
from smqtool.planning.route_file import load_route

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.robust.spec import Uncertainty

__all__ = ["PlanInputs", "load_plan_inputs"]


@dataclass(frozen=True)
class PlanInputs:
    """What a plan is made from.

    Attributes
    ----------
    design : Design
    route : RouteSpec
    uncertainty : Uncertainty or None
        The set planned against (every vertex); None: the nominal design.
    files : dict of str to object
        Each input's role (``design``, ``route``, ``uncertainty``) -> the file read (the uncertainty as named).
    """

    design: Design
    route: RouteSpec
    uncertainty: Uncertainty | None
    files: dict[str, object]

    @property
    def platform(self) -> Platform:
        """The design's platform."""
        return self.design.platform


def load_plan_inputs(design: str, route: str, uncertainty: str | None = None) -> PlanInputs:
    """Load the design, the route and the uncertainty set (file or bundled name each), then check that they plan.

    Raises
    ------
    DesignError, TaskError
        A file is missing or malformed, or the combination cannot be planned
        (:func:`~smqtool.planning.plan.check_supported`), before any work or output.
    """
    d = load_design(design)
    spec = load_route(route)
    unc = None
    if uncertainty is not None:
        from smqtool.robust.uncertainty_file import load_uncertainty

        unc = load_uncertainty(uncertainty)
    check_supported(d.platform, spec, unc)
    files: dict[str, object] = {"design": d.path, "route": spec.source}
    if unc is not None:
        files["uncertainty"] = uncertainty
    return PlanInputs(d, spec, unc, files)
