"""SO(3) helpers against independent references (scipy's expm, definitions)."""

import numpy as np
from scipy.linalg import expm

from smqtool.geometry.so3 import exp_so3, hat, log_so3, rot_from_ypr, vee, ypr_from_rot


def test_hat_is_cross_product_and_vee_inverts():
    rng = np.random.default_rng(1)
    for _ in range(100):
        w, v = rng.standard_normal(3), rng.standard_normal(3)
        np.testing.assert_allclose(hat(w) @ v, np.cross(w, v), atol=1e-14)
        np.testing.assert_allclose(vee(hat(w)), w, atol=1e-15)


def test_exp_matches_matrix_exponential_and_log_inverts():
    rng = np.random.default_rng(2)
    for scale in (1e-9, 1e-3, 1.0, 3.0):
        for _ in range(50):
            w = rng.standard_normal(3)
            w *= scale / np.linalg.norm(w) if scale < 3 else rng.uniform(0.1, 3.1) / np.linalg.norm(w)
            R = exp_so3(w)
            np.testing.assert_allclose(R, expm(hat(w)), atol=1e-13)
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
            np.testing.assert_allclose(log_so3(R), w, atol=1e-9)


def test_ypr_matches_elementary_rotations_and_round_trips():
    rng = np.random.default_rng(3)
    for _ in range(100):
        y, p, r = rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)
        Rz = exp_so3([0, 0, y])
        Ry = exp_so3([0, p, 0])
        Rx = exp_so3([r, 0, 0])
        np.testing.assert_allclose(rot_from_ypr(y, p, r), Rz @ Ry @ Rx, atol=1e-14)
        np.testing.assert_allclose(ypr_from_rot(rot_from_ypr(y, p, r)), [y, p, r], atol=1e-10)
