"""Design studio: design families from a sweep file, evaluated in sweeps or optimised (docs/studio.md).

Layer between simulation and report: builds candidate designs from a base
design and parameters (:mod:`~smqtool.studio.family`), evaluates them
(:mod:`~smqtool.studio.evaluate`) serially or on Dask
(:mod:`~smqtool.parallel`), keeps the results table and its Pareto front
(:mod:`~smqtool.studio.sweep`) or runs differential evolution
(:mod:`~smqtool.studio.optimize`).
"""

from smqtool.parallel import Backend, open_backend
from smqtool.studio.evaluate import Candidate, CandidateResult, CandidateStatus, evaluate
from smqtool.studio.optimize import OptimizeOutcome, optimize
from smqtool.studio.pareto import pareto_mask
from smqtool.studio.spec import SweepSpec, parse_sweep, read_spec
from smqtool.studio.sweep import SweepOutcome, plan, run_sweep

__all__ = [
    "Backend",
    "Candidate",
    "CandidateResult",
    "CandidateStatus",
    "OptimizeOutcome",
    "SweepOutcome",
    "SweepSpec",
    "evaluate",
    "open_backend",
    "optimize",
    "parse_sweep",
    "pareto_mask",
    "plan",
    "read_spec",
    "run_sweep",
]
