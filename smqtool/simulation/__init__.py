"""Closed-loop simulation: plants (rigid, quadrotors), the loop, results."""

from smqtool.simulation.loop.runner import PLANTS, simulate
from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries

__all__ = ["PLANTS", "Metrics", "SimulationResult", "TimeSeries", "simulate"]
