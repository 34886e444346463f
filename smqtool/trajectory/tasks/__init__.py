"""Tasks: trajectory primitives, paths, task files and their specs, sampled trajectories."""
