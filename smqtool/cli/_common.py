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

import os
import signal
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console, ConsoleDimensions
from rich.markup import escape
from typer._click.exceptions import NoArgsIsHelpError, UsageError  # typer's own copy of click
from typer.core import TyperArgument, TyperCommand, TyperGroup

from smqtool.cli._interrupt import EXIT_INTERRUPTED, Interrupt, interrupted, late_interrupt
from smqtool.errors import ArgumentError, SmqError, SolverError
from smqtool.report.serialize import dumps

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_UNDECIDED",
    "EXIT_VERDICT",
    "DPI_HELP",
    "DPI_RANGE",
    "DpiOpt",
    "RequireOpt",
    "SmqCommand",
    "app",
    "SOLVER_CHOICES",
    "bad_option",
    "check_output_file",
    "check_output_folder",
    "console",
    "err_console",
    "one_line",
    "parse_dpi",
    "print_inputs",
    "print_json",
    "check_solver",
    "safe",
]

EXIT_OK, EXIT_VERDICT, EXIT_BAD_INPUT, EXIT_UNDECIDED = 0, 1, 2, 3


def one_line(text: str) -> str:
    """``text`` with every non-printable character (newline, tab, ESC, ...) escaped, so it stays one line."""
    return "".join(ch if ch.isprintable() or ch == " " else ch.encode("unicode_escape").decode("ascii") for ch in text)


def safe(text: str) -> str:
    """``text`` for a rich console: one line (:func:`one_line`) and no markup (``[bold]`` printed as is)."""
    return escape(one_line(text))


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


def _run_guarded(call: Any, command: str) -> int:
    """Run ``call()`` (the click main, non-standalone) and map every outcome to an exit code."""
    previous = Interrupt.install()
    try:
        return _outcome(call, command)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
            sys.unraisablehook = sys.__unraisablehook__


def _outcome(call: Any, command: str) -> int:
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
        return _error_code(exc, command)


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
        command = _command_name(self, argv)

        def call() -> Any:
            return super(_SmqGroup, self).main(
                args=argv, prog_name=prog_name, complete_var=complete_var, standalone_mode=False, **extra
            )

        code = _run_guarded(call, command)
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


#: Width of output that is not a terminal (a pipe, a log file): wide enough that nothing is cut.
PIPE_WIDTH = 1000


class _Console(Console):
    """A rich console that reports a closed pipe as :class:`BrokenPipeError` (rich alone exits 1), and is
    :data:`PIPE_WIDTH` wide when its stream is not a terminal (rich would cut tables at the terminal's or 80
    columns in a log); ``COLUMNS`` still rules when set."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        raise BrokenPipeError

    @property
    def size(self) -> ConsoleDimensions:
        dims = super().size
        if self._width is None and "COLUMNS" not in os.environ and not self.is_terminal:
            return ConsoleDimensions(PIPE_WIDTH, dims.height)
        return dims

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        Console.size.fset(self, new_size)  # type: ignore[attr-defined]


console = _Console()
err_console = _Console(stderr=True)


def print_inputs(files: Mapping[str, object] | Iterable[tuple[str, object]]) -> None:
    """Say which file each input came from, one ``<role> file: <path>`` line each (human output, not ``--json``).

    Parameters
    ----------
    files : Mapping or iterable of (str, path) pairs
        Role (``design``, ``task``, ``scenario``, ``gains``, ``sweep`` ...) -> the file used (a name given on the
        command line resolves to ``./designs/...`` or the bundled copy, :mod:`smqtool.io.locate`).
    """
    for role, path in files.items() if isinstance(files, Mapping) else files:
        console.print(f"{safe(role)} file: {safe(str(path))}", highlight=False, soft_wrap=True)


def print_json(data: Any) -> None:
    """Write ``data`` as indented JSON to stdout (keys in insertion order; never NaN or Infinity)."""
    sys.stdout.write(dumps(data) + "\n")


def bad_option(name: str, problem: str) -> ArgumentError:
    """An error for an impossible option value (exit 2 through the boundary)."""
    return ArgumentError(name, problem)


#: Raster resolutions accepted by ``--dpi`` [dots per inch]: below 10 the fonts cannot be rasterised, above 1200
#: an 11 x 9.5 inch figure alone is over 150 megapixels.
DPI_RANGE = (10, 1200)
#: Help text of every ``--dpi`` option but ``feasible-set plot``'s (whose default is 100).
DPI_HELP = "Raster resolution of the figures written [dots per inch], 10 to 1200 (default: each figure's own, 70-110)."

#: The ``--dpi`` option of every command that writes figures (parse it with :func:`parse_dpi`).
DpiOpt = Annotated[str | None, typer.Option("--dpi", metavar="N", help=DPI_HELP)]
#: The ``--require`` threshold option (check it with :func:`smqtool.cli._require.check_requirements`).
RequireOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--require",
        metavar="FIGURE<op>VALUE",
        help="Exit 1 unless this threshold on a number of the --json output holds (op: >= <= > < ==; nested keys "
        "joined by dots), e.g. 'position_rms_m<=0.05'. Repeatable.",
    ),
]


def parse_dpi(text: str | None, option: str = "--dpi") -> int | None:
    """The ``--dpi`` value: None when not given, else an integer in :data:`DPI_RANGE` (exit 2 otherwise)."""
    if text is None:
        return None
    try:
        n = int(text)
    except ValueError:
        raise bad_option(option, f"must be an integer (got {text!r})") from None
    if not DPI_RANGE[0] <= n <= DPI_RANGE[1]:
        raise bad_option(option, f"must be an integer in [{DPI_RANGE[0]}, {DPI_RANGE[1]}] (got {n})")
    return n


#: Values of every command's ``--solver`` option.
SOLVER_CHOICES = ("auto", "socp", "barrier", "dual", "closed-form")


def check_solver(solver: str) -> None:
    """Refuse an unknown ``--solver`` value before any work, naming the option."""
    if solver not in SOLVER_CHOICES:
        raise bad_option("--solver", f"unknown solver {solver!r} (one of: {', '.join(SOLVER_CHOICES)})")


def _creatable(path: Path, option: str, what: str) -> None:
    """Raise unless the missing ``path`` can be created: its nearest existing ancestor is a writable folder."""
    anc = path.absolute().parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise ArgumentError(option, f"cannot create {what} {one_line(str(path))}: {one_line(str(anc))} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise ArgumentError(option, f"cannot create {what} {one_line(str(path))}: {one_line(str(anc))} is not writable")


def check_output_folder(path: Path, option: str = "--out") -> None:
    """Check, before any work, that ``path`` is (or can be created as) a writable folder; creates nothing.

    Raises
    ------
    ArgumentError
        ``path`` is a file, or a parent is, or the folder (or its nearest existing parent) is not writable.
    """
    if path.exists():
        if not path.is_dir():
            raise ArgumentError(option, f"{one_line(str(path))} exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"folder {one_line(str(path))} is not writable")
        return
    _creatable(path, option, "folder")


def check_output_file(path: Path, option: str = "--out") -> None:
    """Check, before any work, that the file ``path`` can be written (missing parents are created later).

    Raises
    ------
    ArgumentError
        ``path`` is a folder, is not writable, or its parent cannot be created or written.
    """
    if path.is_dir():
        raise ArgumentError(option, f"{one_line(str(path))} is a folder, not a file")
    if path.exists():
        if not os.access(path, os.W_OK) or not os.access(path.parent, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"{one_line(str(path))} is not writable")
        return
    if path.parent.exists() and path.parent.is_dir():
        if not os.access(path.parent, os.W_OK | os.X_OK):
            raise ArgumentError(option, f"folder {one_line(str(path.parent))} is not writable")
        return
    _creatable(path, option, "file")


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
