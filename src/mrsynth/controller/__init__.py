"""Controllers: a strategy as a machine a robot runs, in the task's names."""
