# Two robots patrol opposite corners of a 3x3 grid and must pass each other in the middle.
# Robot 1 patrols r1 and r9; robot 2 patrols r3 and r7.  When robot 1 senses an alarm it must
# stop activating new motions (hold still) until the alarm is over: it keeps heading where it was
# heading, and robot 2 has to work around it.
#
#     r1 | r2 | r3
#     r4 | r5 | r6
#     r7 | r8 | r9
name: patrol_3x3

workspace:
  grid: {rows: 3, cols: 3}

robots:
  - name: robot1
    start: r1
    sensors: [alarm]
    actions: [beacon]
  - name: robot2
    start: r3

env_liveness:
  - "!robot1.alarm"              # alarms do not last forever

sys_safety:
  - robot1.alarm' <-> robot1.beacon'   # the beacon is on exactly during an alarm

sys_liveness:
  - robot1.in(r1)
  - robot1.in(r9)
  - robot2.in(r3)
  - robot2.in(r7)
