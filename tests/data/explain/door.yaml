# One robot, three rooms in a row, a door sensor: "if the door is open, go to r3".
# Unrealizable with interleaved motion: the door may close while the robot is on its way.
name: door
workspace:
  grid: {rows: 1, cols: 3}
robots:
  - {name: robot1, start: r1, sensors: [door]}
env_liveness:
  - robot1.door
sys_safety:
  - "!robot1.door' -> !robot1.heading(r3)'"
sys_liveness:
  - robot1.in(r3)
