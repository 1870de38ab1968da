"""Why a task has no controller, in the user's own lines (``mrsynth explain``).

* :mod:`~mrsynth.explanation.candidates`: the lines and generated groups an explanation may blame;
* :mod:`~mrsynth.explanation.core`: a minimal unrealizable core by delta debugging over the
  realizability fixpoint;
* :mod:`~mrsynth.explanation.kinds`: deadlock or livelock (Raman & Kress-Gazit, T-RO 2013), with the
  safety lines that conflict in the state where the system is stuck (a SAT core);
* :mod:`~mrsynth.explanation.story`: the environment's winning play in words, the system trying
  its best move at each step;
* :mod:`~mrsynth.explanation.repair`: the lines that would make the task realizable (assumptions
  to add, checked, weakest first; guarantees to drop);
* :mod:`~mrsynth.explanation.checks`: warnings for realizable tasks that are wrong all the same;
* :mod:`~mrsynth.explanation.report`: all of it for one game, as text or JSON.
"""
