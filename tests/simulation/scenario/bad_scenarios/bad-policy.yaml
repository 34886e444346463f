infeasible_policy: clip
