"""Play a controller, or lose to the environment's counterstrategy, step by step (``mrsynth play``).

* :mod:`~mrsynth.play.session`: the state of one play (the legal moves at this step in the task's
  names, step, undo, the step list), no web code;
* :mod:`~mrsynth.play.events`: the step list as a sensor event file that ``mrsynth simulate
  --environment EVENTS.yaml`` replays in physics;
* :mod:`~mrsynth.play.server`: the local web page and its JSON API;
* :mod:`~mrsynth.cli.play`: the ``mrsynth play`` subcommand.

slugs' ``--interactiveStrategy`` and LTLMoP's counterstrategy visualisation (Raman &
Kress-Gazit, "Explaining impossible high-level robot behaviors", IEEE T-RO 29(1), 2013) are the
models.
"""
