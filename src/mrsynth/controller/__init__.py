"""The controller: explicit strategies and counterstrategies, and their forms.

``strategy.py`` holds the types (:class:`~mrsynth.controller.strategy.Strategy`,
:class:`~mrsynth.controller.strategy.StrategyNode`); the forms import them, never the other
way: ``graph.py`` (a networkx graph over variable names, and back), ``strategy_json.py`` (slugs'
explicit JSON strategy), ``minimize.py`` (a smaller machine the verifier still accepts).
"""
