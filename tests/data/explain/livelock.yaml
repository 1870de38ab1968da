# One mistake: r3 lies behind r2, which robot1 may never head to, so its goal r3 is out of reach.
name: livelock
workspace:
  grid: {rows: 1, cols: 3}
robots:
  - {name: robot1, start: r1, sensors: [alarm], actions: [beacon]}
sys_safety:
  - robot1.alarm' -> robot1.beacon'
  - "!robot1.heading(r2)'"
sys_liveness:
  - robot1.in(r1)
  - robot1.in(r3)
