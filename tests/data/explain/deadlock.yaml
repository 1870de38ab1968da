# One mistake: when the alarm sounds, the two beacon lines ask for the beacon on and off.
name: deadlock
workspace:
  grid: {rows: 1, cols: 3}
robots:
  - {name: robot1, start: r1, sensors: [alarm], actions: [beacon, horn]}
sys_safety:
  - robot1.alarm' -> robot1.beacon'
  - robot1.horn' -> robot1.in(r1)'
  - robot1.alarm' -> !robot1.beacon'
sys_liveness:
  - robot1.in(r3)
  - robot1.in(r1)
