"""Display decimation: bucket minimum and maximum against a brute-force check, flagged samples always kept."""

from __future__ import annotations

import numpy as np

from smqtool.report.simulation.display import envelope_index, sample_index


def test_envelope_keeps_every_bucket_extreme_and_the_ends():
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.standard_normal((10_001, 2)), axis=0)
    y[4321, 1] = 1e3  # a one-sample spike
    idx = envelope_index(y, max_points=500)
    assert idx[0] == 0 and idx[-1] == y.shape[0] - 1 and np.all(np.diff(idx) > 0)
    assert idx.size <= 2 * 2 * 500 + 50  # two per bucket per column, plus the tail
    assert 4321 in idx
    k = int(np.ceil(2 * y.shape[0] / 500))
    for c in range(2):  # brute force: the extremes of every bucket are among the kept samples
        for start in range(0, (y.shape[0] // k) * k, k):
            block = y[start : start + k, c]
            assert start + int(block.argmax()) in idx and start + int(block.argmin()) in idx
    np.testing.assert_array_equal(envelope_index(y[:300], max_points=500), np.arange(300))


def test_envelope_keeps_non_finite_samples_as_gaps():
    y = np.linspace(0.0, 1.0, 5000)
    y[2500] = np.nan
    assert 2500 in envelope_index(y, max_points=100)


def test_sample_index_keeps_every_flagged_sample():
    flagged = np.zeros(100_000, dtype=bool)
    flagged[[1, 77_777, 99_999]] = True
    idx = sample_index(flagged.size, 400, flagged)
    assert set(np.flatnonzero(flagged)) <= set(idx.tolist())
    assert 400 <= idx.size <= 404 and np.all(np.diff(idx) > 0)
