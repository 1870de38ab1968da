# Sensor events for the replay of Example 1 drawn in docs/example1_interleaved.png, in the spirit
# of Fig. 3 of Raman & Kress-Gazit (ICRA 2014): robot 1 senses glass on its way to r4, enters r4,
# then senses metal (and no longer glass) and takes it to r2; robot 2 heads for r1 meanwhile.
# The times fit the strategy mrsynth's explicit back end synthesizes (robot 1 goes through r2,
# robot 2 through r3: the mirror image of the paper's run).  Made with
#
#   mrsynth simulate examples/example1.yaml --environment docs/example1_fig3_events.yaml \
#       --steps 26 --panels 6 --png docs/example1_interleaved.png
- {time: 3.4, robot1.glass: true}
- {time: 5.0, robot1.glass: false, robot1.metal: true}
- {time: 9.0, robot1.metal: false}
