"""A notice on stderr while numba compiles kernels (the first run after an install, or after an edit).

numba caches every compiled kernel on disk (``cache=True``); a later run loads it in
milliseconds. The first run compiles for tens of seconds, which would otherwise look
like a hang. :func:`install_compile_notice` (called by the command-line entry point)
listens to numba's ``numba:compile`` event, which fires for a real compilation and
not for a load from the cache, and then

- writes ONE line, ``compiling kernels, first run only (cached for later runs)``, at the
  first compilation of the process, whether or not stderr is a terminal;
- on a terminal, keeps an elapsed-time line going while compilation lasts
  (``  compiling kernels: 12 s``, rewritten in place and erased when compiling stops).

stdout is never written (``--json`` output stays clean). numba is not imported here:
when it is not loaded yet, the listener is registered right after its import, so a
command that never uses numba does not pay for importing it.

:func:`prefer_fast_compile` sets numba's LLVM optimisation level to 1 (``NUMBA_OPT=1``)
unless the user chose one. Measured on the bundled designs (``tests/benchmarks/bench_numba_opt.py``):
the kernels run as fast at level 1 as at numba's default 3 (scalar 3- and 6-vector code,
nothing for the heavier passes to vectorise), and the first ``smqtool run`` takes about
8 % less CPU time (most of the compile time is numba's own typing, which the level does
not change). The results are the same bit for bit: without fast-math, LLVM keeps
IEEE semantics at every level.

This is a base module (like :mod:`smqtool.errors`): any layer may import it.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
import threading
import time
from types import ModuleType
from typing import Any, TextIO

__all__ = ["NOTICE", "OPT_LEVEL", "CompileNotice", "install_compile_notice", "prefer_fast_compile"]

#: The line written at the first compilation of a process.
NOTICE = "compiling kernels, first run only (cached for later runs)"

#: numba's LLVM optimisation level for smqtool's kernels, unless ``NUMBA_OPT`` is set.
OPT_LEVEL = "1"

#: Seconds between two updates of the elapsed-time line (terminal only).
TICK = 0.5


class CompileNotice:
    """Listener of numba's ``numba:compile`` events: the notice line and the elapsed-time line.

    Parameters
    ----------
    stream : text stream
        Where to write (stderr).
    interactive : bool
        Keep an elapsed-time line going (a terminal); otherwise only the notice line.
    """

    def __init__(self, stream: TextIO, interactive: bool) -> None:
        self.stream = stream
        self.interactive = interactive
        self.announced = False
        self.depth = 0  # nested compilations (a kernel compiles the kernels it calls)
        self.started = 0.0  # time.monotonic() of the first compilation [s]
        self._lock = threading.Lock()
        self._active = threading.Event()
        self._shown = False  # the elapsed-time line is on the screen
        self._ticker: threading.Thread | None = None

    def start(self) -> None:
        """A compilation began."""
        with self._lock:
            self.depth += 1
            if self.depth > 1:
                return
            if not self.announced:
                self.announced = True
                self.started = time.monotonic()
                self._write(NOTICE + "\n")
            if self.interactive:
                self._active.set()
                if self._ticker is None:
                    self._ticker = threading.Thread(target=self._tick, name="smqtool-compile-notice", daemon=True)
                    self._ticker.start()

    def end(self) -> None:
        """A compilation ended (successfully or not)."""
        with self._lock:
            self.depth = max(self.depth - 1, 0)
            if self.depth == 0 and self.interactive:
                self._active.clear()
                self._erase()

    def _tick(self) -> None:
        while True:
            self._active.wait()
            time.sleep(TICK)
            with self._lock:
                if self._active.is_set():
                    self._shown = True
                    self._write(f"\r  compiling kernels: {time.monotonic() - self.started:.0f} s")

    def _erase(self) -> None:
        if self._shown:
            self._shown = False
            self._write("\r\x1b[K")

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # stderr closed: the notice is not worth an error
            pass


class _AfterImport(importlib.abc.MetaPathFinder):
    """Runs ``then()`` right after ``numba`` is imported (a one-shot post-import hook)."""

    def __init__(self, then: Any) -> None:
        self.then = then

    def find_spec(self, fullname: str, path: Any, target: ModuleType | None = None) -> Any:
        if fullname != "numba":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        loader = spec.loader
        run = loader.exec_module
        then = self.then

        def exec_module(module: ModuleType) -> None:
            run(module)
            then()

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


_installed: CompileNotice | None = None


def install_compile_notice(stream: TextIO | None = None, interactive: bool | None = None) -> CompileNotice:
    """Write the compile notice (module docstring) for the rest of the process; idempotent.

    Parameters
    ----------
    stream : text stream, optional
        Default ``sys.stderr``.
    interactive : bool, optional
        Keep an elapsed-time line going; default: ``stream`` is a terminal.

    Returns
    -------
    CompileNotice
        The listener (the one already installed, on a second call).
    """
    global _installed
    if _installed is not None:
        return _installed
    out = sys.stderr if stream is None else stream
    if interactive is None:
        try:
            interactive = out.isatty()
        except (AttributeError, ValueError):
            interactive = False
    notice = CompileNotice(out, interactive)
    _installed = notice

    def register() -> None:
        from numba.core import event

        class _Listener(event.Listener):
            def on_start(self, ev: Any) -> None:
                notice.start()

            def on_end(self, ev: Any) -> None:
                notice.end()

        event.register("numba:compile", _Listener())

    if "numba" in sys.modules:
        register()
    else:
        sys.meta_path.insert(0, _AfterImport(register))
    return notice


def prefer_fast_compile() -> bool:
    """Set ``NUMBA_OPT`` to :data:`OPT_LEVEL` before numba is imported, unless the user set it.

    numba reads ``NUMBA_OPT`` once, when it is imported: after that (numba imported by
    the user's own code first) this does nothing. Child processes (Dask workers, the
    tool's own subprocesses) inherit the setting.

    Returns
    -------
    bool
        Whether the level was set here.
    """
    if "numba" in sys.modules or "NUMBA_OPT" in os.environ:
        return False
    os.environ["NUMBA_OPT"] = OPT_LEVEL
    return True
