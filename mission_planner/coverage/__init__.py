"""coverage: cells, passes, Dubins weights, the GTSP and its solvers, tours and paths (metres)."""
