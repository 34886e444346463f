"""The closed loop: the runner, its Python reference loop and the compiled loops, what a run records."""
