"""smqtool: analysis and design of SmQ aerial platforms.

An SmQ platform is a rigid frame carried by n quadrotors on passive spherical
joints, each acting as a rotating thrust vector confined to a cone and a
magnitude bound. The theory is the SmQ paper; docs/conventions.md fixes the conventions the code uses.
"""

from smqtool._jit import prefer_fast_compile
from smqtool.errors import DesignError, InfeasibleError, SmqError, SolverError, TaskError

__version__ = "0.1.0"

prefer_fast_compile()  # numba's LLVM level 1: same kernel speed, less compile time (smqtool._jit)

__all__ = ["DesignError", "InfeasibleError", "SmqError", "SolverError", "TaskError", "__version__"]
