"""A strategy as a self-contained Python module: a controller to run without mrsynth.

:func:`python_module` writes the source of a module that imports nothing (not even the
standard library) and defines

* ``INPUTS`` and ``OUTPUTS``: name -> the values it takes, in the task's names
  (:mod:`mrsynth.controller.machine`): for a task under interleaved motion the inputs are each
  robot's region ``robot1.in`` and its sensors ``robot1.glass``, the outputs the region it heads
  for ``robot1.heading`` and its actions ``robot1.carrying_glass``;
* ``class Controller`` with ``reset()`` and ``step(inputs: dict) -> dict``: the first ``step``
  after ``reset`` takes the initial inputs and returns the initial outputs; every later one takes
  the inputs of the next step and returns the outputs the strategy answers with;
* ``class ControllerError(ValueError)``, raised by ``step`` for inputs that are not a dict of
  exactly the ``INPUTS`` names with allowed values, and its subclass ``NoTransition``, raised when
  the controller has no transition on the inputs given: the environment broke an assumption the
  strategy relies on (``env_safety``, or ``env_init`` on the first step).  After an error the
  controller stays where it was.

The module holds the strategy's nodes as tables (one line per node), so its size grows with the
strategy's; the tables are the strategy's, node for node (``Controller.node`` is the strategy's
node id).
"""

from __future__ import annotations

from .. import __version__
from ..game.bits import BitGame
from .strategy import Strategy
from .machine import NamedMachine, named_machine

_RUNTIME = '''

class ControllerError(ValueError):
    """Inputs the controller cannot take: unknown or missing names, values outside a domain."""


class NoTransition(ControllerError):
    """The controller has no transition on these inputs (an environment assumption is broken)."""


def _show(names, values):
    return ", ".join(f"{n}={v!r}" for n, v in zip(names, values))


class Controller:
    """The synthesized strategy as a Mealy machine over INPUTS and OUTPUTS."""

    def __init__(self):
        self.reset()

    def reset(self, outputs=None):
        """Start again: the next step is the first.

        ``outputs`` (a dict over OUTPUTS, optional) picks, among the initial states with the
        first inputs, the one whose outputs are these: where the robots really start.
        """
        self._start = None if outputs is None else self._key(outputs, OUTPUTS, "output")
        self._node = None

    @property
    def node(self):
        """The strategy node the controller is in (None before the first step)."""
        return self._node

    def step(self, inputs):
        """Read one step's inputs (a dict over INPUTS); return its outputs (a dict over OUTPUTS).

        Raises ControllerError for bad names or values, NoTransition when the controller has no
        transition on these inputs.
        """
        key = self._key(inputs, INPUTS, "input")
        if self._node is None:
            nodes = [n for n in _INITIAL.get(key, ())
                     if self._start is None or _OUTPUT_VALUES[n] == self._start]
            if not nodes:
                raise NoTransition(
                    "no initial state with inputs " + _show(_INPUT_NAMES, key)
                    + ("" if self._start is None else " and outputs "
                       + _show(_OUTPUT_NAMES, self._start))
                    + ": they break the initial condition the controller was built for")
            node = nodes[0]
        else:
            node = _TRANSITIONS[self._node].get(key)
            if node is None:
                allowed = list(_TRANSITIONS[self._node])
                shown = "; ".join(_show(_INPUT_NAMES, k) for k in allowed[:3])
                more = f" (and {len(allowed) - 3} more)" if len(allowed) > 3 else ""
                raise NoTransition(
                    f"no transition from node {self._node} on inputs "
                    + _show(_INPUT_NAMES, key)
                    + ": the environment broke an assumption the controller relies on; "
                    + f"allowed here: {shown}{more}")
        self._node = node
        return dict(zip(_OUTPUT_NAMES, _OUTPUT_VALUES[node]))

    @staticmethod
    def _key(values, domains, what):
        if not isinstance(values, dict):
            raise ControllerError(f"{what}s must be a dict, not {type(values).__name__}")
        unknown = [n for n in values if n not in domains]
        if unknown:
            raise ControllerError(f"unknown {what} {unknown[0]!r}; the {what}s are "
                                  + ", ".join(domains))
        missing = [n for n in domains if n not in values]
        if missing:
            raise ControllerError(f"missing {what} {missing[0]!r}")
        key = []
        for name, allowed in domains.items():
            value = values[name]
            if value not in allowed or (isinstance(value, bool)
                                        != isinstance(allowed[0], bool)):
                raise ControllerError(f"{what} {name} = {value!r} is not one of "
                                      + ", ".join(repr(v) for v in allowed))
            key.append(value)
        return tuple(key)
'''


def _dict_lines(name: str, table: dict, comment: str) -> list[str]:
    lines = [f"# {comment}", f"{name} = {{"]
    lines += [f"    {key!r}: {value!r}," for key, value in table.items()]
    lines.append("}")
    return lines


def python_source(machine: NamedMachine, *, module: str = "controller",
                  source: str | None = None) -> str:
    """The text of the module for ``machine`` (see the module docstring of this file)."""
    def listing(domains):
        return "\n".join(f"    {n}: {', '.join(repr(v) for v in values)}"
                         for n, values in domains.items())

    first_key = next(iter(machine.initial), tuple(v[0] for v in machine.inputs.values()))
    first_in = dict(zip(machine.inputs, first_key))
    made_from = f" from {source}" if source else ""
    doc = f'''"""Controller for {machine.name!r}, written by mrsynth {__version__}{made_from}.

Self-contained: it imports nothing.  Each step, give the inputs (the environment's values) and
get the outputs (what the robots do)::

    from {module} import Controller, NoTransition
    controller = Controller()
    outputs = controller.step({first_in!r})  # the first step
    outputs = controller.step(next_inputs)  # every later step

``step`` raises ``NoTransition`` when the inputs break an assumption the controller relies on,
and ``ControllerError`` for unknown names or values.

Inputs:
{listing(machine.inputs)}
Outputs:
{listing(machine.outputs)}
"""
'''
    lines = [doc]
    lines += _dict_lines("INPUTS", machine.inputs, "input name -> its values (game variables: "
                         + (", ".join(machine.variables[n] for n in machine.inputs) or "none")
                         + ")")
    lines += _dict_lines("OUTPUTS", machine.outputs, "output name -> its values (game "
                         "variables: " + (", ".join(machine.variables[n]
                                                    for n in machine.outputs) or "none") + ")")
    lines += ["", "_INPUT_NAMES = tuple(INPUTS)", "_OUTPUT_NAMES = tuple(OUTPUTS)", ""]
    lines += _dict_lines("_OUTPUT_VALUES", dict(sorted(machine.node_outputs.items())),
                         "node -> its outputs, in OUTPUTS order")
    lines.append("")
    lines += _dict_lines("_INITIAL", machine.initial,
                         "first inputs -> the initial nodes with them")
    lines.append("")
    lines += _dict_lines("_TRANSITIONS", dict(sorted(machine.transitions.items())),
                         "node -> next inputs -> successor node")
    return "\n".join(lines) + "\n" + _RUNTIME


def python_module(strategy: Strategy, bitgame: BitGame, *, module: str = "controller",
                  source: str | None = None) -> str:
    """The source of a self-contained Python module running ``strategy``.

    Parameters
    ----------
    strategy
        A strategy (not a counterstrategy) for ``bitgame``.
    bitgame
        The game; its task gives the names.
    module
        The module's name, for the usage example in its docstring.
    source
        What it was made from (the strategy file), for its docstring.

    Raises
    ------
    StrategyError
        See :func:`mrsynth.controller.machine.named_machine`.
    """
    return python_source(named_machine(strategy, bitgame), module=module, source=source)
