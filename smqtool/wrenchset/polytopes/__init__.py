"""Polytope approximations of the feasible set and of the force/moment sets, and their export."""
