# One mistake: the two alarm assumptions contradict each other, so the environment has no move
# and the (otherwise unrealizable) task is realizable, vacuously.
name: unsatisfiable_assumption
workspace:
  grid: {rows: 1, cols: 3}
robots:
  - {name: robot1, start: r1, sensors: [alarm], actions: [beacon]}
env_safety:
  - robot1.alarm'
  - robot1.alarm -> robot1.alarm'
  - "!robot1.alarm'"
sys_safety:
  - "!robot1.heading(r2)'"
sys_liveness:
  - robot1.in(r3)
