"""smqtool: analysis and design of SmQ aerial platforms.

An SmQ platform is a rigid frame carried by n quadrotors on passive spherical
joints, each acting as a rotating thrust vector confined to a cone and a
magnitude bound. The theory is the SmQ paper; docs/conventions.md fixes the conventions the code uses.
"""

from smqtool.errors import DesignError, InfeasibleError, SmqError, SolverError, TaskError

__version__ = "0.1.0"

__all__ = ["DesignError", "InfeasibleError", "SmqError", "SolverError", "TaskError", "__version__"]
