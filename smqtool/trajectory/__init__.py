"""Tasks (desired trajectories), required wrench by inverse dynamics, certification and time scaling."""

from smqtool.trajectory.tasks.task import Task, build_task, load_task

__all__ = ["Task", "build_task", "load_task"]
