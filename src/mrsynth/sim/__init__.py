"""Replay synthesized strategies in a headless pymunk world, with pictures.

The simulator runs a strategy (or, for an unrealizable specification, the environment's
counterstrategy) as the hybrid controller of Raman & Kress-Gazit (ICRA 2014), Sec. III-E, and
checks the run as it goes.  Modules, each with one job:

=================  =========================================================================
``world``          the physics: outer walls of the workspace, disc robots, fixed time step
``motion``         motion controllers: drive to an activated region through the shared edge
``environment``    sensor models: scripted events (YAML) and seeded random toggles
``abstraction``    the strategy's side: robot variables of a game, input bits, goals
``executor``       the hybrid controller: discrete steps, completions, checks, the trace
``goals``          the goal monitor (visits of each system goal, round robin)
``trace``          the record of a run and its JSON form
``render``         a Fig. 3-style PNG and an animated GIF of a trace (matplotlib, Agg)
``report``         the summary the command line prints, the counterstrategy's story
``cli``            ``mrsynth simulate``
=================  =========================================================================

Nothing is imported here, so that ``import mrsynth.sim`` costs nothing; import the modules.
"""
