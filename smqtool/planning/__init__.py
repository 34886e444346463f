"""Motion planning through waypoints and corridors under the exact SmQ constraints (``smqtool plan``).

See docs/planning.md.
"""
