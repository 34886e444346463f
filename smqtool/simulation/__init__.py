"""Closed-loop simulation: plants (rigid, quadrotors), the loop, results."""

from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries
from smqtool.simulation.runner import PLANTS, simulate

__all__ = ["PLANTS", "Metrics", "SimulationResult", "TimeSeries", "simulate"]
