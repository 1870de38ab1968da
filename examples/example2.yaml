# Example 2 of Raman & Kress-Gazit (ICRA 2014), Fig. 1b, as SEMANTICS.md section 3 states it.
# Robot 1 heads for r2 whenever it senses glass and back to r1 whenever it does not; robot 2
# must visit r4 infinitely often.  Expected: unrealizable one robot at a time (the environment
# toggles glass every step, so robot 1 moves every step and robot 2 never may), realizable with
# interleaved motion.
name: example2

# Six rooms in two rows, named row by row from the top-left:
#
#     r1 | r2 | r3
#     ---+----+---
#     r4 | r5 | r6
workspace:
  grid: {rows: 2, cols: 3}

robots:
  - name: robot1
    start: r1
    sensors: [glass]
  - name: robot2
    start: r6

proximity: true

# heading(r) is the activation of the motion to r; under one-at-a-time motion it is the same
# as in(r).  The second formula starts with `!`, so it is quoted.
sys_safety:
  - robot1.glass' -> robot1.heading(r2)'
  - "!robot1.glass' -> robot1.heading(r1)'"

sys_liveness:
  - robot2.in(r4)
