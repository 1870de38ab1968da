"""Why a task has no controller, in the user's own lines (``mrsynth explain``).

* :mod:`~mrsynth.explain.candidates`: the lines and generated groups an explanation may blame;
* :mod:`~mrsynth.explain.core`: a minimal unrealizable core by delta debugging over the
  realizability fixpoint;
* :mod:`~mrsynth.explain.kinds`: deadlock or livelock (Raman & Kress-Gazit, T-RO 2013), with the
  safety lines that conflict in the state where the system is stuck (a SAT core);
* :mod:`~mrsynth.explain.story`: the environment's winning play in words;
* :mod:`~mrsynth.explain.checks`: warnings for realizable tasks that are wrong all the same;
* :mod:`~mrsynth.explain.report`: all of it for one game, as text or JSON.
"""
