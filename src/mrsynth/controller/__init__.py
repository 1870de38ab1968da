"""The controller: explicit strategies and counterstrategies, and their forms.

``strategy.py`` holds the types (:class:`~mrsynth.controller.strategy.Strategy`,
:class:`~mrsynth.controller.strategy.StrategyNode`); the forms import them, never the other
way: ``graph.py`` (a networkx graph over variable names, and back), ``strategy_json.py`` (slugs'
explicit JSON strategy), ``minimize.py`` (a smaller machine the verifier still accepts),
``machine.py`` (a machine over the task's names that a robot runs), ``python_code.py`` and
``named_json.py`` (that machine as a self-contained Python module or as JSON).
"""
