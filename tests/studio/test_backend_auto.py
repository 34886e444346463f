"""The automatic backend (no --workers): serial unless the work left is worth a cluster's start-up (issue 22)."""

import time
from contextlib import contextmanager

import pytest

import smqtool.parallel as backend
from smqtool.parallel import open_backend


@pytest.fixture
def fake_cluster(monkeypatch):
    started = []

    @contextmanager
    def fake(n):
        started.append(n)
        yield "client"

    monkeypatch.setattr(backend, "_local_cluster", fake)
    monkeypatch.setattr(backend, "cores", lambda: 2)
    monkeypatch.setattr(backend.os, "getloadavg", lambda: (1.0, 1.0, 1.0))  # an idle machine (this process)
    return started


def test_little_work_stays_serial(fake_cluster):
    with open_backend(None) as b:
        assert list(b.imap_unordered(lambda x: x * x, range(30))) == [x * x for x in range(30)]
    assert fake_cluster == [] and b.client is None
    assert b.description == "serial (in this process; too little work to gain from worker processes)"


def test_much_work_starts_the_cluster_after_the_probe(fake_cluster, monkeypatch):
    monkeypatch.setattr(backend, "PROBE_S", 0.05)
    monkeypatch.setattr(backend, "STARTUP_S", 0.2)
    with open_backend(None) as b:
        b._decide(per_item=0.01, remaining=100)  # 1 s of serial work left, 0.5 s saved by 2 workers > 0.2 s
        assert fake_cluster == [2] and b.client == "client" and b.workers == 2
        assert b.description == "Dask LocalCluster of 2 worker processes"


def test_probe_evaluates_serially_then_decides(fake_cluster, monkeypatch):
    monkeypatch.setattr(backend, "PROBE_S", 0.05)
    decided = []
    monkeypatch.setattr(backend.Backend, "_decide", lambda self, per, rem: decided.append((per, rem)) or None)
    with open_backend(None) as b:
        b.auto = {"workers": 2}
        items = list(range(40))
        done = list(b._probe(lambda x: time.sleep(0.01) or x, items))
    assert done == list(range(len(done))) and 3 <= len(done) < 40
    ((per, rem),) = decided
    assert rem == 40 - len(done) and per >= 0.01
    assert items == list(range(len(done), 40))  # the rest is left for the chosen backend


def test_crossover_rule(fake_cluster, monkeypatch):
    """remaining x (1 - 1/cores) > STARTUP_S: with 2 cores, 5 s of start-up pays from 10 s of serial work."""
    cases = [(0.012, 800, False), (0.012, 900, True), (0.084, 110, False), (0.084, 130, True)]
    for per_item, remaining, starts in cases:
        fake_cluster.clear()
        with open_backend(None) as b:
            b._decide(per_item, remaining)
        assert bool(fake_cluster) is starts, (per_item, remaining)


def test_a_loaded_machine_stays_serial(fake_cluster, monkeypatch):
    """Load average 5 on 2 cores (measured on the shared machine: 2 workers lost at every size there)."""
    monkeypatch.setattr(backend.os, "getloadavg", lambda: (5.0, 5.0, 5.0))
    assert backend.speedup(2) == 1.0
    with open_backend(None) as b:
        b._decide(0.013, 10_000)  # 130 s of serial work
    assert fake_cluster == [] and b.client is None
