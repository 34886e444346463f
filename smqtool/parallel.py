"""Where candidates are evaluated: in-process (serial) or on a Dask cluster (dask.distributed).

* ``workers=0``: serially in this process (no Dask).
* ``workers=N >= 1``: a :class:`distributed.LocalCluster` of N single-threaded
  worker processes, started and closed here.
* ``workers=None`` (automatic): serially at first; once :data:`PROBE_S` seconds
  of work are done (or all of it), the remaining work is estimated from the
  time per item so far, and a LocalCluster of one worker per core is started
  only when it saves time: when ``remaining x (1 - 1/s) > STARTUP_S``, with
  ``STARTUP_S`` the measured fixed cost of a 2-worker cluster and ``s`` the
  expected speed-up, the cores not busy with other work (:func:`speedup`; a
  loaded machine gains nothing from more processes). docs/studio.md gives the
  crossover.
* ``scheduler="tcp://host:port"``: an existing cluster (e.g. ``dask scheduler``
  plus ``dask worker`` on other machines); it is not closed here.

Worker processes ignore Ctrl-C (:func:`_start_cluster`), so a Ctrl-C at the
terminal, which reaches the whole process group, interrupts only this
process; the cluster is then closed here and the workers end quietly. A
Ctrl-C during the cluster's start-up interrupts once the cluster is up (and
closed again); only one pressed while the worker processes are being
created, a fraction of a second, is ignored.

Results never depend on the backend: each candidate is evaluated on its own
and the caller orders rows by candidate index.
"""

from __future__ import annotations

import logging
import os
import re
import signal
import socket
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smqtool.errors import ArgumentError

__all__ = ["PROBE_S", "STARTUP_S", "Backend", "cores", "open_backend", "speedup"]

#: [s] serial work done before the automatic backend decides whether to start worker processes.
PROBE_S = 1.0
#: [s] fixed wall-time cost of a 2-worker LocalCluster: start, imports in the workers, close (measured, docs/studio.md).
STARTUP_S = 5.0


#: Dask settings of the LocalCluster's worker processes. Dask's nanny starts each worker with
#: ``MALLOC_TRIM_THRESHOLD_=65536``: glibc then hands freed memory back to the system at once, and the
#: next run of a simulation faults its arrays' pages in again (a 24 s rigid run: 78 ms of CPU time
#: instead of 58 ms, a third of it system time; tests/benchmarks/bench_campaign.py). The variable is
#: left unset (glibc's own adaptive threshold); results do not change, only speed and memory held.
_WORKER_ENVIRON = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def speedup(workers: int) -> float:
    """Expected speed-up of ``workers`` processes: the cores not busy with other work (load average), >= 1."""
    try:
        others = max(0.0, os.getloadavg()[0] - 1.0)  # this process counts 1
    except (AttributeError, OSError):
        others = 0.0
    return max(1.0, min(float(workers), cores() - others))


@dataclass
class Backend:
    """A running backend: ``client`` is None while evaluating serially.

    ``auto`` holds the automatic backend's pending decision (module docstring): how many workers
    it would start, and ``expected`` items of work the caller announced (:meth:`expect`).
    """

    client: Any
    workers: int
    description: str
    auto: dict[str, Any] | None = None
    _stack: ExitStack | None = field(default=None, repr=False)

    @property
    def label(self) -> str:
        """A short name for a progress bar: ``serial`` or ``N workers``."""
        return "serial" if self.client is None else _workers(self.workers)

    def expect(self, items: int) -> None:
        """Announce how many items (``map`` calls in total) the run will evaluate (the automatic choice uses it)."""
        if self.auto is not None:
            self.auto["expected"] = items

    def _decide(self, per_item: float, remaining: int) -> None:
        """Start the LocalCluster when the remaining serial work exceeds its start-up cost (module docstring)."""
        assert self.auto is not None and self._stack is not None
        n = self.auto["workers"]
        self.auto = None
        if n >= 2 and per_item * remaining * (1.0 - 1.0 / speedup(n)) > STARTUP_S:
            self.client = self._stack.enter_context(_local_cluster(n))
            self.workers = n
            self.description = f"Dask LocalCluster of {_workers(n, 'worker process')}"
        else:
            self.description = "serial (in this process; too little work to gain from worker processes)"

    def _probe(self, fn: Callable[[Any], Any], items: list[Any]) -> Iterator[Any]:
        t0 = time.perf_counter()
        for k, it in enumerate(items):
            yield fn(it)
            if time.perf_counter() - t0 >= PROBE_S or k + 1 == len(items):
                self._decide((time.perf_counter() - t0) / (k + 1), len(items) - k - 1)
                del items[: k + 1]
                return

    def imap_unordered(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        """``fn(item)`` for every item, yielded as they finish (serial: in order)."""
        items = list(items)
        if self.auto is not None and items:
            yield from self._probe(fn, items)
        if self.client is None:
            for it in items:
                yield fn(it)
            return
        from distributed import as_completed

        futures = self.client.map(fn, items, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            self.client.cancel(futures)

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
        """``[fn(item) for item in items]`` in order (the ``workers`` map of differential evolution)."""
        items = list(items)
        if self.auto is not None and items:
            t0 = time.perf_counter()
            out = [fn(it) for it in items]
            expected = self.auto.get("expected", len(items))
            self.auto["done"] = done = self.auto.get("done", 0) + len(items)
            if time.perf_counter() - t0 >= PROBE_S or done >= expected:
                self._decide((time.perf_counter() - t0) / len(items), max(0, expected - done))
            return out
        if self.client is None:
            return [fn(it) for it in items]
        return list(self.client.gather(self.client.map(fn, items, pure=False)))


def _probe(address: str) -> None:
    """Fail fast (one line) when a tcp:// scheduler address refuses connections."""
    m = re.fullmatch(r"tcp://\[?([^\]]+?)\]?:(\d+)", address.strip())
    if m is None:
        return  # other protocols: let the client try
    try:
        socket.create_connection((m.group(1), int(m.group(2))), timeout=5.0).close()
    except OSError as exc:
        raise ArgumentError("--scheduler", f"cannot connect to {address} ({exc.strerror or exc})") from None


def _child_count() -> int | None:
    """Child processes of this process started by multiprocessing's spawn (Linux ``/proc``; None elsewhere)."""
    try:
        tasks = os.listdir("/proc/self/task")
        kids = [k for t in tasks for k in Path(f"/proc/self/task/{t}/children").read_text().split()]
    except OSError:
        return None
    n = 0
    for k in kids:
        try:
            n += b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()
        except OSError:
            pass  # ended meanwhile
    return n


def _start_cluster(workers: int) -> Any:
    """A LocalCluster whose worker processes ignore SIGINT from birth (module docstring).

    SIGINT is set to SIG_IGN while the cluster creates its worker processes (they inherit the
    disposition, and Python keeps an ignored SIGINT ignored), in a helper thread; as soon as the
    processes exist the handler is back, and a Ctrl-C during the rest of the start-up raises
    KeyboardInterrupt here once the cluster is up and closed again.
    """
    import dask
    from distributed import LocalCluster

    # The scheduler's HTTP server moves to a free port when 8787 is taken (another cluster on this machine)
    # and says so with a UserWarning that is no concern of this command's user.
    warnings.filterwarnings("ignore", message=r"Port \d+ is already in use", category=UserWarning)

    def build() -> None:
        try:
            with dask.config.set(_WORKER_ENVIRON):
                box["cluster"] = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.CRITICAL,  # worker shutdown chatter (heartbeats to a closed scheduler)
                )
        except BaseException as exc:  # re-raised in the calling thread
            box["error"] = exc

    box: dict[str, Any] = {}
    main = threading.current_thread() is threading.main_thread()
    before = _child_count()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    builder = threading.Thread(target=build, name="smqtool-cluster-start", daemon=True)
    builder.start()
    try:
        while builder.is_alive() and (before is None or (_child_count() or 0) < before + workers):
            time.sleep(0.005)  # without /proc: SIGINT stays ignored for the whole start-up
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
    try:
        while builder.is_alive():
            builder.join(0.05)
    except KeyboardInterrupt:
        builder.join()
        if "cluster" in box:
            box["cluster"].close()
        raise
    if "error" in box:
        raise box["error"]
    return box["cluster"]


@contextmanager
def _local_cluster(workers: int) -> Iterator[Any]:
    """A client of a new LocalCluster of ``workers`` processes that ignore Ctrl-C; closed at the end."""
    from distributed import Client

    cluster = _start_cluster(workers)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


@contextmanager
def open_backend(workers: int | None, scheduler: str | None = None) -> Iterator[Backend]:
    """Start (and finally close) a backend.

    Parameters
    ----------
    workers : int or None
        0: serial in-process; N >= 1: a LocalCluster of N processes (ignored with ``scheduler``);
        None: automatic (module docstring).
    scheduler : str, optional
        Address of an existing Dask scheduler.

    Raises
    ------
    ArgumentError
        ``workers`` < 0, or the scheduler cannot be reached.
    """
    if workers is not None and workers < 0:
        raise ArgumentError("--workers", f"must be >= 0 (0: serial, in this process), got {workers}")
    if scheduler is None and workers == 0:
        yield Backend(None, 1, "serial (in this process)")
        return
    if scheduler is not None:
        from distributed import Client

        _probe(scheduler)
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ArgumentError("--scheduler", f"cannot connect to {scheduler} ({exc})") from None
        try:
            n = max(1, len(client.scheduler_info().get("workers", {})))
            yield Backend(client, n, f"Dask cluster at {scheduler} ({_workers(n)})")
        finally:
            client.close()
        return
    if workers is None:
        with ExitStack() as stack:
            n = cores()
            yield Backend(None, n, "serial (in this process) for now", {"workers": n}, stack)
        return
    with _local_cluster(workers) as client:
        yield Backend(client, workers, f"Dask LocalCluster of {_workers(workers, 'worker process')}")


def _workers(n: int, word: str = "worker") -> str:
    plural = word + ("es" if word.endswith("s") else "s")
    return f"{n} {word if n == 1 else plural}"
