"""Reference solvers of the wrench set (one solver per file): cvxpy and Clarabel SOCPs."""
