"""Exception hierarchy of smqtool.

The library never prints or exits; it raises one of these. ``smqtool.cli`` is
the single error boundary that turns them into one line on stderr and exit
code 2 (bad input) or reports a failed verdict with exit code 1.
"""

from __future__ import annotations

__all__ = [
    "SmqError",
    "DesignError",
    "TaskError",
    "ArgumentError",
    "BudgetError",
    "InfeasibleError",
    "SolverError",
    "UndecidedError",
]


class SmqError(Exception):
    """Base class of every error smqtool raises on purpose."""


class DesignError(SmqError, ValueError):
    """A design (or other input) file is malformed or physically impossible.

    Parameters
    ----------
    source : str
        The file (or bundled design name) the problem was found in.
    field : str
        Dotted path of the offending field, e.g. ``quadrotors[2].mass``;
        empty when the problem concerns the whole file.
    problem : str
        What is wrong, in a few words.
    """

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source = source
        self.field = field
        self.problem = problem
        where = f"{source}: {field}: " if field else f"{source}: "
        super().__init__(where + problem)


class TaskError(DesignError):
    """A task (trajectory) or scenario file is malformed or impossible."""


class ArgumentError(SmqError, ValueError):
    """An argument or option value is impossible (a library call's or a CLI option's).

    Parameters
    ----------
    name : str
        The argument or option, e.g. ``--samples`` or ``joint_range``.
    problem : str
        What is wrong, in a few words (with the allowed range where there is one).
    """

    def __init__(self, name: str, problem: str) -> None:
        self.name = name
        self.problem = problem
        super().__init__(f"option {name}: {problem}" if name.startswith("-") else f"{name}: {problem}")


class BudgetError(ArgumentError):
    """The work asked for exceeds a stated budget (steps, samples, memory); says how to raise it."""


class InfeasibleError(SmqError):
    """A wrench (or task) asked for lies outside the feasible set."""


class SolverError(SmqError):
    """A numerical solver failed or returned an unusable status."""


class UndecidedError(SolverError):
    """A well-formed input on which the numerics could not reach a verdict ("could not decide").

    Distinct from bad input: the CLI reports it with its own exit code (3).
    """
