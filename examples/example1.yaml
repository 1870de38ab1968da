# Example 1 of Raman & Kress-Gazit, "Synthesis for Multi-Robot Controllers with Interleaved
# Motion" (ICRA 2014), Fig. 1a, as SEMANTICS.md section 3 states it: two recycling robots in
# four rooms.  Robot 1 takes glass to r4 and metal to r2 and visits r4; robot 2 visits r1.
# The paper's slugs automaton for it had 204 states.
name: example1

# The rooms, written out as polygons to show the format (the same rooms as
# `grid: {rows: 2, cols: 2}`).  Coordinates are [x, y] with y pointing up:
#
#     r1 | r2        y = 2
#     ---+---        y = 1
#     r3 | r4        y = 0
#   x = 0  1  2
#
# Rooms that share a wall of positive length are adjacent: r1-r2, r1-r3, r2-r4, r3-r4.
# r1 and r4 meet only at the corner (1, 1), so they are not adjacent.
workspace:
  regions:
    r1: [[0, 1], [1, 1], [1, 2], [0, 2]]
    r2: [[1, 1], [2, 1], [2, 2], [1, 2]]
    r3: [[0, 0], [1, 0], [1, 1], [0, 1]]
    r4: [[1, 0], [2, 0], [2, 1], [1, 1]]

# Each robot senses glass and metal (environment inputs) and can carry either (system outputs).
robots:
  - name: robot1
    start: r1
    sensors: [glass, metal]
    actions: [carrying_glass, carrying_metal]
  - name: robot2
    start: r4
    sensors: [glass, metal]
    actions: [carrying_glass, carrying_metal]

# The paper's proximity constraint: no two robots are ever in one room.
proximity: true

# Both robots start carrying nothing.  (Where they start comes from `start` above; a formula
# that starts with `!` must be quoted, because YAML reads a leading `!` as a tag.)
sys_init:
  - "!robot1.carrying_glass & !robot1.carrying_metal"
  - "!robot2.carrying_glass & !robot2.carrying_metal"

# A robot that senses glass (metal) picks it up: it carries it in the same step.
sys_safety:
  - robot1.glass' -> robot1.carrying_glass'
  - robot1.metal' -> robot1.carrying_metal'
  - robot2.glass' -> robot2.carrying_glass'
  - robot2.metal' -> robot2.carrying_metal'

# One goal per line, each to be met infinitely often.
sys_liveness:
  - robot1.carrying_glass -> robot1.in(r4)   # glass goes to r4
  - robot1.carrying_metal -> robot1.in(r2)   # metal goes to r2
  - robot1.in(r4)
  - robot2.in(r1)
