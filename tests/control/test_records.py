"""The controllers' kernel records for the compiled closed loop (``kernel_data()``, issue 23)."""

from __future__ import annotations

import numpy as np

from smqtool.control.records import LAW_S2Q, LAW_SE3, ControllerData
from smqtool.control.s2q import S2QController
from smqtool.control.se3 import Gains, SE3Controller
from smqtool.io import load_design


def test_se3_record_holds_the_model_and_gains():
    p = load_design("s3q-prototype").platform
    g = Gains(k_x=3.0, k_r=4.0, k_v=5.0, eta=np.array([1.0, 2.0, 3.0]))
    d = SE3Controller(p, g, np.array([0.0, 0.0, 0.1])).kernel_data()
    assert isinstance(d, ControllerData) and d.kind == LAW_SE3
    assert (d.mbar, d.g, d.k_x, d.k_r, d.k_v) == (p.mbar, p.gravity, 3.0, 4.0, 5.0)
    np.testing.assert_array_equal(d.J, p.Jbar)
    np.testing.assert_array_equal(d.eta, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(d.d_e, [0.0, 0.0, 0.1])
    assert all(a.flags.c_contiguous and a.dtype == np.float64 for a in (d.d_e, d.J, d.eta, *d.mats))


def test_s2q_record_carries_its_matrices():
    p = load_design("s2q-prototype").platform
    c = S2QController(p, Gains(), p.d_e)
    d = c.kernel_data()
    assert d.kind == LAW_S2Q and len(d.mats) == 7
    for a, b in zip(d.mats, c.packed(), strict=True):
        np.testing.assert_array_equal(a, b)
