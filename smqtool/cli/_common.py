"""Shared pieces of the command-line layer: the typer app, the error boundary, output helpers.

The ``smqtool.cli`` package is the only code that prints or exits, and
``_SmqGroup.main`` is its single error boundary. Exit codes (also in ``smqtool --help``):

=====  =================================================================================
0      success (also when the reader of stdout went away: ``smqtool ... | head -1``); also ``smqtool``
       or a command group (``smqtool design``) alone, which print their help on stdout
1      a failed verdict: ``--require`` not met, task not certified, simulation diverged
2      bad input: a malformed file, an impossible option, a usage error (one line: missing argument,
       unknown option or command, bad choice, extra argument, option without its value), an unusable ``--out``
3      could not decide: a solver failed on a well-formed input (:class:`UndecidedError`)
130    interrupted (Ctrl-C); no partial output is kept
=====  =================================================================================

Every error is ONE line on stderr, ``error: <command>: <problem>``, control characters escaped (:func:`one_line`).
"""

from __future__ import annotations

import json
import os
import signal
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, NoReturn, get_args

import typer
from typer._click.exceptions import NoArgsIsHelpError, UsageError  # typer's own copy of click
from typer.core import TyperArgument, TyperCommand, TyperGroup

from smqtool.cli._interrupt import EXIT_INTERRUPTED, Interrupt, interrupted, late_interrupt
from smqtool.errors import SmqError, SolverError
from smqtool.io.out_paths import check_output_file, check_output_folder
from smqtool.report.console.streams import console, err_console, one_line, print_inputs, print_json, safe

if TYPE_CHECKING:
    from smqtool.io.loader import Design
    from smqtool.model.platform import Platform
    from smqtool.simulation.result import SimulationResult
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.trajectory.tasks.task import Task

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_UNDECIDED", "EXIT_VERDICT", "DPI_HELP", "DPI_RANGE",
           "DesignArg", "DpiOpt", "DurationOpt", "GainsOpt", "JsonOpt", "PlantName", "PlantOpt", "RequireOpt",
           "SCHEDULER_ENV", "SOLVER_CHOICES", "ScenarioOpt", "SmqCommand", "SolverOpt", "TaskArg", "app",
           "check_output_file", "check_output_folder", "console", "emit", "err_console", "fly", "one_line",
           "print_inputs", "print_json", "refuse_without_hover", "require_option", "safe", "stop",
           "verdict"]  # fmt: skip

EXIT_OK, EXIT_VERDICT, EXIT_BAD_INPUT, EXIT_UNDECIDED = 0, 1, 2, 3


def _command_name(group: TyperGroup, args: Sequence[str]) -> str:
    """The (sub)command named by ``args``, e.g. ``"feasible-set plot"``; ``"smqtool"`` when there is none."""
    names: list[str] = []
    commands: Mapping[str, Any] | None = group.commands
    for a in args:
        if a.startswith("-") or commands is None or a not in commands:
            break
        names.append(a)
        commands = getattr(commands[a], "commands", None)
    return " ".join(names) or "smqtool"


def _quiet_stdout() -> None:
    """Point stdout at /dev/null after its reader went away, so the interpreter's final flush is silent."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return  # not a real file (a test runner's buffer)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _fail(command: str, problem: str, code: int) -> int:
    try:
        sys.stderr.write(f"error: {one_line(command)}: {one_line(problem)}\n")
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):
        pass
    return code


def _run_guarded(call: Any, command: Callable[[], str]) -> int:
    """Run ``call()`` (the click main) and map every outcome to an exit code; ``command()`` names it, if need be."""
    previous = Interrupt.install()
    try:
        return _outcome(call, command)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
            sys.unraisablehook = sys.__unraisablehook__


def _outcome(call: Any, command: Callable[[], str]) -> int:
    try:
        rv = call()
        sys.stdout.flush()
        if Interrupt.seen():  # typer's main turned the KeyboardInterrupt into a silent exit
            return interrupted()
        return rv if isinstance(rv, int) else EXIT_OK
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except KeyboardInterrupt as exc:
        return interrupted(exc)
    except BaseException as exc:
        if Interrupt.seen():  # an error raised while the interrupted code cleaned up
            return interrupted(exc)
        return _error_code(exc, command())  # named inside the guard: naming imports the command's module


def _error_code(exc: BaseException, command: str) -> int:
    """Exit code (and the one stderr line) of an exception that reached the boundary; re-raises bugs."""
    try:
        raise exc
    except typer.Exit as e:
        return e.exit_code
    except NoArgsIsHelpError as e:  # bare ``smqtool`` or ``smqtool design``: asking for help, not a usage error
        sys.stdout.write(e.format_message() + "\n")
        return EXIT_OK
    except UsageError as e:  # from the parser: no such option, missing argument, bad value
        return _fail(command, f"{e.format_message()} (see --help)", EXIT_BAD_INPUT)
    except typer.TyperException as e:
        return _fail(command, e.format_message(), EXIT_BAD_INPUT)
    except typer.Abort:
        return _fail(command, "aborted", EXIT_VERDICT)
    except SolverError as e:  # includes UndecidedError: the input was fine, the numerics could not decide
        return _fail(command, f"could not decide: {e}", EXIT_UNDECIDED)
    except SmqError as e:
        return _fail(command, str(e), EXIT_BAD_INPUT)
    except MemoryError:
        return _fail(
            command, "out of memory: reduce the duration, rate, samples or directions asked for", EXIT_BAD_INPUT
        )
    except OSError as e:  # the file system refused an output (checked up front where possible)
        where = f"{e.filename}: " if e.filename else ""
        return _fail(command, f"{where}{e.strerror or e}", EXIT_BAD_INPUT)


class _SmqGroup(TyperGroup):
    """Click group whose ``main`` is the single error boundary (see the module docstring)."""

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        argv = list(sys.argv[1:] if args is None else args)

        def call() -> Any:
            return super(_SmqGroup, self).main(
                args=argv, prog_name=prog_name, complete_var=complete_var, standalone_mode=False, **extra
            )

        code = _run_guarded(call, lambda: _command_name(self, argv))
        if standalone_mode:
            if args is None:  # the console script (not an in-process caller): see late_interrupt
                late_interrupt(code)
            sys.exit(code)
        return code

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt as exc:  # typer's main would turn it into a silent exit 130
            raise typer.Exit(interrupted(exc)) from None
        except BaseException as exc:
            if Interrupt.seen():  # typer's main must not see an error raised while cleaning up
                raise typer.Exit(interrupted(exc)) from None
            raise


class SmqCommand(TyperCommand):
    """A command whose usage line names its arguments the usual way: ``DESIGN TASK``, ``[TASK]``, ``DESIGNS...``.

    (This typer writes required arguments as ``{design}``, which reads like a placeholder left unfilled.)
    Every command registers with ``cls=SmqCommand``.
    """

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if isinstance(param, TyperArgument):
                name = (param.metavar or param.name or "").upper() + ("..." if param.nargs != 1 else "")
                pieces.append(name if param.required else f"[{name}]")
            else:
                pieces.extend(param.get_usage_pieces(ctx))
        return pieces


app = typer.Typer(
    cls=_SmqGroup,
    help="Analysis and design tool for SmQ aerial platforms (quadrotors on passive spherical joints).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    epilog="Exit codes: 0 success, 1 failed verdict (requirement not met, not certified, diverged), "
    "2 bad input or usage, 3 could not decide (a solver failed on a well-formed input), 130 interrupted.",
)


#: Raster resolutions accepted by ``--dpi`` [dots per inch]: below 10 the fonts cannot be rasterised, above 1200
#: an 11 x 9.5 inch figure alone is over 150 megapixels.
DPI_RANGE = (10, 1200)
#: Help text of every ``--dpi`` option.
DPI_HELP = "Raster resolution of the figures written [dots per inch], 10 to 1200 (default: each figure's own, 70-110)."

#: The ``--dpi`` option of every command that writes figures (typer refuses a value outside :data:`DPI_RANGE`).
DpiOpt = Annotated[int | None, typer.Option("--dpi", metavar="N", min=DPI_RANGE[0], max=DPI_RANGE[1], help=DPI_HELP)]


def require_option(example: str) -> Any:
    """The ``--require`` threshold option, its help showing ``example``.

    The thresholds are checked by :mod:`smqtool.report.documents.requirements`.

    Use it as ``Annotated[list[str] | None, require_option("...")]``.
    """
    return typer.Option(
        "--require",
        metavar="FIGURE<op>VALUE",
        help="Exit 1 unless this threshold on a number of the --json output holds (op: >= <= > < == !=; "
        f"nested keys joined by dots), e.g. '{example}'. Repeatable.",
    )


#: The ``--require`` threshold option of ``simulate`` and ``certify-trajectory``.
RequireOpt = Annotated[list[str] | None, require_option("position_rms_m<=0.05")]


#: Values of every command's ``--solver`` option (kept here so that --help needs no solver import).
SolverName = Literal["auto", "socp", "barrier", "dual", "closed-form"]
SOLVER_CHOICES: tuple[str, ...] = get_args(SolverName)
#: The ``--solver`` option: typer refuses any other value, naming the option.
SolverOpt = Annotated[
    SolverName,
    typer.Option("--solver", help="Allocation solver: auto (the fastest valid one), socp, barrier, dual, closed-form."),
]
#: The ``--json`` flag of every command that prints a document.
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON instead of tables (stable keys, see README).")]
#: The design argument of every command that takes one design.
DesignArg = Annotated[
    str, typer.Argument(help="Design YAML file, or the name of a bundled design (e.g. s3q-prototype).")
]


def stop(code: int, message: str | None = None) -> NoReturn:
    """Exit with ``code`` after ``message`` (one line on stderr, when given): the failed-verdict exit of a command."""
    if message:
        err_console.print(safe(message), highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def emit(
    doc: Mapping[str, Any] | str | None,
    json_out: bool,
    lines: Callable[[], Iterable[Any]] | None = None,
    *,
    inputs: Mapping[str, object] | Iterable[tuple[str, object]] | None = None,
    thresholds: Sequence[str] = (),
    ok: bool = True,
    why: str | None = None,
    why_always: bool = False,
    **print_kw: Any,
) -> None:
    """The end of a command: check ``--require`` on its document, print it, exit 1 on a failed verdict.

    Parameters
    ----------
    doc : Mapping, str or None
        The command's JSON document (or its text, as written to a file); the thresholds are checked on it first,
        so that an unknown figure exits 2 before anything is printed. None: a command without ``--json``.
    json_out : bool
        Print ``doc`` (``--json``); else the ``inputs`` lines (:func:`print_inputs`) and ``lines()``.
    lines : callable, optional
        The human output (rich renderables or text), computed only without ``--json``.
    thresholds : sequence of str
        The parsed ``--require`` expressions.
    ok : bool
        The command's own verdict; when False, ``why`` (if given) is said on stderr: without ``--json`` (the
        document says it), or always with ``why_always`` (a run that did not complete).
    **print_kw
        Passed to ``console.print`` for each line (``highlight``, ``soft_wrap``).
    """
    from smqtool.report.documents.requirements import check_requirements

    figures = json.loads(doc) if isinstance(doc, str) else doc
    failed = check_requirements(figures, thresholds) if thresholds and figures is not None else []
    if json_out and isinstance(doc, str):
        sys.stdout.write(doc)
    elif json_out and doc is not None:
        print_json(doc)
    else:
        if inputs is not None:
            print_inputs(inputs)
        for line in lines() if lines is not None else ():
            console.print(line, **print_kw)
    if not ok and why and (why_always or not json_out):
        err_console.print(safe(why), highlight=False, soft_wrap=True)
    verdict(failed, ok)


def verdict(failed: Sequence[str], ok: bool = True) -> None:
    """Say which ``--require`` thresholds were not met (one line) and exit 1 unless all are and ``ok``."""
    if failed:
        err_console.print(f"requirement not met: {safe('; '.join(failed))}", highlight=False)
    if failed or not ok:
        raise typer.Exit(EXIT_VERDICT)


# ---- simulate and run: their shared options, the inputs they load, the hover refusal, the flight ------------

#: Environment variable naming a Dask scheduler (``--scheduler`` of campaigns and ``design sweep|optimize``).
SCHEDULER_ENV = "SMQTOOL_DASK_SCHEDULER"

PlantName = Literal["rigid", "quadrotors", "mujoco"]

TaskArg = Annotated[str, typer.Argument(help="Task YAML file or bundled task name (designs/tasks).")]
GainsOpt = Annotated[
    Path | None, typer.Option("--gains", help="Gains YAML (k_x, k_r, k_v, eta); overrides the scenario's.")
]
ScenarioOpt = Annotated[
    str | None,
    typer.Option(
        "--scenario",
        help="Scenario YAML file or bundled name (designs/scenarios): noise, delay, "
        "pushes, mismatch, gains, rates. Default: ideal, noise-free.",
    ),
]
PlantOpt = Annotated[
    PlantName,
    typer.Option(
        "--plant",
        help="'rigid': reduced dynamics (4), exact thrust; 'quadrotors': + attitude dynamics (8), lag, stops; "
        "'mujoco': MuJoCo multibody model with joint-stop torques (pip install mujoco).",
    ),
]
DurationOpt = Annotated[
    float | None, typer.Option("--duration", help="Simulated time [s] (default: scenario's, else the task's).")
]


def refuse_without_hover(platform: Platform) -> None:
    """Exit 1 with one line when the design cannot hover at level attitude (``simulate`` and ``run``, before any work).

    :func:`smqtool.allocation.hover.hover_refusal` decides; a hover that no solver could decide is "could not
    decide" (its UndecidedError, exit 3).
    """
    from smqtool.allocation.hover import hover_refusal

    if (why := hover_refusal(platform)) is not None:
        stop(EXIT_VERDICT, why)


def fly(d: Design, tk: Task, sc: ScenarioSpec, plant: str, solver: str, quiet: bool) -> SimulationResult:
    """The closed-loop run, with a progress bar on a terminal's stderr (none with ``--json``)."""
    from smqtool.report.console.progress import fraction_bar
    from smqtool.simulation.loop.runner import simulate

    with fraction_bar("simulating", quiet) as progress:
        return simulate(d.platform, tk, sc, plant=plant, solver=solver, progress=progress)


def _version(value: bool) -> None:
    if value:
        from smqtool import __version__

        typer.echo(f"smqtool {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", callback=_version, is_eager=True
    ),
) -> None:
    """Analysis and design tool for SmQ aerial platforms (quadrotors on passive spherical joints)."""
