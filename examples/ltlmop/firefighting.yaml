# Two robots on LTLMoP's firefighting floor plan (examples/firefighting in LTLMoP), read from
# the map file as it is: six rooms, two walls (obstacles) and the boundary, which are no rooms.
# The firefighter patrols the bedroom and the kitchen and sprays whenever it senses fire; the
# medic keeps returning to the porch and the living room.  No two robots in one room.
name: firefighting

workspace:
  regions_file: floorplan.regions

robots:
  - name: firefighter
    start: kitchen
    sensors: [fire]
    actions: [spray]
  - name: medic
    start: porch

sys_safety:
  - firefighter.spray' <-> firefighter.fire'

sys_liveness:
  - firefighter.in(bedroom)
  - firefighter.in(kitchen)
  - medic.in(porch)
  - medic.in(living)
