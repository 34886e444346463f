"""Hostile-input fuzz suite for the smqtool CLI (issue 14); see README.md in this folder."""
