"""The worst cases of one design that ``check-design`` reports: over an uncertainty set, and after failures."""

from __future__ import annotations

from smqtool.model.platform import Platform
from smqtool.robust.faults import FaultAnalysis, analyse_faults
from smqtool.robust.figures import RobustCapability, robust_capability
from smqtool.robust.spec import Uncertainty

__all__ = ["worst_cases"]


def worst_cases(
    platform: Platform, uncertainty: Uncertainty | None, faults: int
) -> tuple[RobustCapability | None, FaultAnalysis | None]:
    """The worst-case figures over ``uncertainty`` and the failure cases of ``faults`` quadrotors.

    Parameters
    ----------
    platform : Platform
    uncertainty : Uncertainty or None
        The uncertainty set (:func:`~smqtool.robust.uncertainty_file.load_uncertainty`); None: no worst cases.
    faults : int
        Quadrotors failed at once (1 or 2, fewer than ``platform.n``); 0: no failure cases.

    Returns
    -------
    tuple
        ``(robust, faults)``: :func:`~smqtool.robust.figures.robust_capability` and
        :func:`~smqtool.robust.faults.analyse_faults`, each None when not asked for.

    Raises
    ------
    ArgumentError
        The uncertainty set does not fit the design, or ``faults`` is out of range.
    """
    robust = robust_capability(platform, uncertainty) if uncertainty is not None else None
    return robust, analyse_faults(platform, faults) if faults else None
