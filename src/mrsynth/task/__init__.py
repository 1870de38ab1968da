"""The robot task: workspace, robots and the user's formulas (:mod:`.task`), and the YAML task-file
reader (:mod:`.taskfile`)."""
