"""Time-optimal retiming along a task's path (TOPP-RA-style reachability under the exact sets)."""
