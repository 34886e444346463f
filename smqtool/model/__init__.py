"""Platform model: frozen dataclasses, mass properties, B(d) and its analysis."""

from smqtool.model.actuation import ActuationAnalysis, analyse_actuation
from smqtool.model.decomposition import PassiveDecomposition
from smqtool.model.platform import Frame, Platform, Quadrotor

__all__ = ["ActuationAnalysis", "Frame", "PassiveDecomposition", "Platform", "Quadrotor", "analyse_actuation"]
