"""Compiled (numba) kernels of the closed loops: steps, sensors, environment, records."""
