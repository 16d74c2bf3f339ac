"""Files users keep: problem files, plans, trajectories, reports (all written atomically)."""
