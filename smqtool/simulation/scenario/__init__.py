"""Scenario files and their typed specs."""
