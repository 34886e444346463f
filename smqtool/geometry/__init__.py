"""Rigid-body geometry: SO(3), hat/vee, rotation parametrisations."""

from smqtool.geometry.so3 import (
    exp_so3,
    hat,
    log_so3,
    rot_from_ypr,
    vee,
    ypr_from_rot,
)

__all__ = ["exp_so3", "hat", "log_so3", "rot_from_ypr", "vee", "ypr_from_rot"]
