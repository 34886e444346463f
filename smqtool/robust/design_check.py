"""One check of a design, as ``check-design`` asks for it: the assessment, and over an uncertainty set and
failed quadrotors their worst cases.

:func:`check_design` reads the uncertainty file (checked against the design), checks the number of failures,
and composes :func:`smqtool.wrenchset.assessment.assess_design` with
:func:`smqtool.robust.worst_cases.worst_cases`; it returns one frozen :class:`DesignCheck`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from smqtool.errors import ArgumentError

if TYPE_CHECKING:
    from smqtool.io.loader import Design
    from smqtool.robust.faults import FaultAnalysis
    from smqtool.robust.figures import RobustCapability
    from smqtool.robust.spec import Uncertainty
    from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["DesignCheck", "check_design"]


@dataclass(frozen=True)
class DesignCheck:
    """Everything :func:`check_design` computed.

    Attributes
    ----------
    assessment : DesignAssessment
        Actuation, level hover and the capability figures.
    uncertainty : Uncertainty or None
        The uncertainty set read (None when none was given).
    robust : RobustCapability or None
        The figures' exact worst cases over ``uncertainty``.
    faults : FaultAnalysis or None
        Every failure of the number of quadrotors asked for (None for none).
    """

    assessment: DesignAssessment
    uncertainty: Uncertainty | None
    robust: RobustCapability | None
    faults: FaultAnalysis | None


def check_design(design: Design, uncertainty: str | None = None, faults: int | None = None) -> DesignCheck:
    """Assess ``design``; with an uncertainty file its worst cases, with ``faults`` its failure cases.

    Parameters
    ----------
    design : Design
        :func:`smqtool.io.loader.load_design`.
    uncertainty : str, optional
        An uncertainty file, or the name of a bundled one (``--uncertainty``).
    faults : int, optional
        Quadrotors failed at once (``--faults``, 1 or 2); default: the uncertainty file's ``faults.count``
        (0 without a file).

    Raises
    ------
    DesignError
        A malformed uncertainty file, or one that does not fit the design (its field named).
    ArgumentError
        ``--faults`` that leaves no quadrotor, before any work.
    """
    from smqtool.robust.uncertainty_file import check_against, load_uncertainty

    platform = design.platform
    unc = load_uncertainty(uncertainty) if uncertainty is not None else None
    if unc is not None:
        check_against(unc, platform)
    count = faults if faults is not None else (unc.fault_count if unc else 0)
    if count >= platform.n:
        raise ArgumentError("--faults", f"{count} failures leave no quadrotor of the {platform.n} of {platform.name}")
    from smqtool.robust.worst_cases import worst_cases
    from smqtool.wrenchset.assessment import assess_design

    rep = assess_design(design)
    robust, fa = worst_cases(platform, unc, count)
    return DesignCheck(rep, unc, robust, fa)
