"""Wall time numba spends compiling kernels inside a block (the first run's compile time).

A kernel compiles at its first call, inside the simulation's timed loop: the first run of a
command after an install spends most of its wall time compiling (about 5 s of a 5.5 s
"simulation" here), and its real-time factor, simulated time over that wall time, read 4.4
where a cached run reads 400. :func:`compile_clock` listens to numba's ``numba:compile``
event (the one behind the compile notice, :mod:`smqtool._jit`; it fires for a real
compilation, not for a load from the cache) and sums the wall time of the outermost
compilations, so that the runner can state the compile time apart and leave it out of the
real-time factor.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from numba.core import event

__all__ = ["CompileClock", "compile_clock"]


class CompileClock:
    """Total wall time of the outermost numba compilations seen (:func:`compile_clock`)."""

    def __init__(self) -> None:
        self._listener = event.TimingListener()

    @property
    def seconds(self) -> float:
        """Wall time spent compiling [s] (0 when nothing compiled: every kernel came from the cache)."""
        return float(self._listener.duration) if self._listener.done else 0.0


@contextmanager
def compile_clock() -> Iterator[CompileClock]:
    """Measure the compile time of the enclosed block: ``with compile_clock() as c: ...; c.seconds``."""
    clock = CompileClock()
    with event.install_listener("numba:compile", clock._listener):
        yield clock
