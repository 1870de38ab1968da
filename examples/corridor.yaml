# Hand-drawn polygons that are not a grid: rooms around an L-shaped hall.
#
#   y=3  +------+------+------+
#        | lab  | hall |store |      hall is L-shaped: it shares two walls with store (its
#   y=2  +------+      +------+      left and its bottom wall); lab and office open onto the
#        |office|             |      hall and onto each other; dock opens onto the hall only.
#   y=1  +------+------+------+
#                      | dock |
#   y=0                +------+
#       x=0     1      2      3
#
# A courier waits in the dock, fetches parcels from the store and delivers them in the lab.
name: corridor

workspace:
  regions:
    lab:    [[0, 2], [1, 2], [1, 3], [0, 3]]
    office: [[0, 1], [1, 1], [1, 2], [0, 2]]
    hall:   [[1, 1], [3, 1], [3, 2], [2, 2], [2, 3], [1, 3]]
    store:  [[2, 2], [3, 2], [3, 3], [2, 3]]
    dock:   [[2, 0], [3, 0], [3, 1], [2, 1]]

robots:
  - name: courier
    start: dock
    sensors: [request]      # someone in the lab asks for a parcel
    actions: [deliver]

sys_safety:
  - courier.deliver' -> courier.in(lab)'   # deliveries happen in the lab only

sys_liveness:
  - courier.request -> courier.deliver     # requests are answered, infinitely often
  - courier.in(store)
  - courier.in(dock)
