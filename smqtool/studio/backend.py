"""Where candidates are evaluated: in-process (serial) or on a Dask cluster (dask.distributed).

* ``workers=0``: serially in this process (no Dask).
* ``workers=N >= 1``: a :class:`distributed.LocalCluster` of N single-threaded
  worker processes, started and closed here.
* ``scheduler="tcp://host:port"``: an existing cluster (e.g. ``dask scheduler``
  plus ``dask worker`` on other machines); it is not closed here.

Results never depend on the backend: each candidate is evaluated on its own
and the caller orders rows by candidate index.
"""

from __future__ import annotations

import logging
import re
import socket
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from smqtool.errors import ArgumentError

__all__ = ["Backend", "open_backend"]


@dataclass
class Backend:
    """A running backend: ``client`` is None for the serial one."""

    client: Any
    workers: int
    description: str

    def imap_unordered(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        """``fn(item)`` for every item, yielded as they finish (serial: in order)."""
        items = list(items)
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


@contextmanager
def open_backend(workers: int, scheduler: str | None = None) -> Iterator[Backend]:
    """Start (and finally close) a backend.

    Parameters
    ----------
    workers : int
        0: serial in-process; N >= 1: a LocalCluster of N processes (ignored with ``scheduler``).
    scheduler : str, optional
        Address of an existing Dask scheduler.

    Raises
    ------
    ArgumentError
        ``workers`` < 0, or the scheduler cannot be reached.
    """
    if workers < 0:
        raise ArgumentError("--workers", f"must be >= 0 (0: serial, in this process), got {workers}")
    if scheduler is None and workers == 0:
        yield Backend(None, 1, "serial (in this process)")
        return
    from distributed import Client, LocalCluster

    if scheduler is not None:
        _probe(scheduler)
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ArgumentError("--scheduler", f"cannot connect to {scheduler} ({exc})") from None
        try:
            n = max(1, len(client.scheduler_info().get("workers", {})))
            yield Backend(client, n, f"Dask cluster at {scheduler} ({n} workers)")
        finally:
            client.close()
        return
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.CRITICAL,  # worker shutdown chatter (heartbeats to a closed scheduler)
    )
    try:
        client = Client(cluster)
        try:
            yield Backend(client, workers, f"Dask LocalCluster of {workers} worker processes")
        finally:
            client.close()
    finally:
        cluster.close()
