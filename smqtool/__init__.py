"""smqtool: analysis and design of SmQ aerial platforms.

An SmQ platform is a rigid frame carried by n quadrotors on passive spherical
joints, each acting as a rotating thrust vector confined to a cone and a
magnitude bound. The theory is the SmQ paper; docs/conventions.md fixes the conventions the code uses.

Importing smqtool changes nothing process-wide: numba's LLVM level 1 (``NUMBA_OPT=1``, the shorter
first run) is chosen by the command-line entry point (:func:`smqtool.__main__.run`), so a notebook
keeps its own numba settings.
"""

from smqtool.errors import DesignError, InfeasibleError, SmqError, SolverError, TaskError

__version__ = "0.1.0"

__all__ = ["DesignError", "InfeasibleError", "SmqError", "SolverError", "TaskError", "__version__"]
