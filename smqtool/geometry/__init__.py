"""Rigid-body geometry: SO(3), hat/vee, rotation parametrisations."""

from smqtool.geometry.so3 import (
    cross3,
    exp_so3,
    hat,
    log_so3,
    rot_from_ypr,
    vee,
    vee3,
    ypr_from_rot,
)

__all__ = ["cross3", "vee3", "exp_so3", "hat", "log_so3", "rot_from_ypr", "vee", "ypr_from_rot"]
