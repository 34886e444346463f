"""Presentation of a simulation run: figures, tables, HTML report, metrics.json."""
