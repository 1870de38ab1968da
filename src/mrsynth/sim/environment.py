"""Environment models: where the sensor values of a simulated run come from.

Each model gives the sensor values as a function of the simulated time only, so that two runs
under different motion models (or strategies) see the same sensor signal:

:class:`ScriptedEnvironment`
    A list of timed events, read from YAML such as ``- {time: 2.0, robot1.glass: true}``.
:class:`RandomEnvironment`
    Time is cut into slots of ``period`` seconds; at the start of every slot each sensor
    toggles with probability ``toggle_probability``, drawn from the numpy ``Generator`` passed in.

The third kind of environment, the counterstrategy of an unrealizable specification, chooses
completions as well as sensors and is played by :class:`mrsynth.sim.executor.Executor` itself.

Sensor names are game variables (``robot1_glass``); event files may also write them as robot
propositions (``robot1.glass``).
"""

from __future__ import annotations

import bisect
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Protocol, Sequence

import yaml

from ..errors import SpecError

if TYPE_CHECKING:
    import numpy as np

log = logging.getLogger(__name__)


class Environment(Protocol):
    """A source of sensor values over time."""

    #: a short description for reports ("random (p = 0.2 per 0.5 s)", "scripted: events.yaml")
    description: str
    #: whether a value the strategy does not admit is an error (True) or ignored (False)
    strict: bool

    def initial(self) -> dict[str, bool]:
        """The sensor values at time 0."""

    def sensors_at(self, time: float) -> dict[str, bool]:
        """The sensor values at ``time``."""


@dataclass(frozen=True)
class SensorEvent:
    """At ``time``, the sensors in ``values`` take those values."""

    time: float
    values: tuple[tuple[str, bool], ...]


class ScriptedEnvironment:
    """Sensor values set by timed events; every sensor is false until an event sets it.

    Parameters
    ----------
    sensors
        The sensor variables of the game.
    events
        The events, in any order (sorted by time; events at one time apply in the given order).
    description
        How reports name this environment.

    Raises
    ------
    SpecError
        An event names an unknown sensor or has a negative or non-finite time.
    """

    strict = True

    def __init__(self, sensors: Sequence[str], events: Sequence[SensorEvent] = (), *,
                 description: str = "scripted") -> None:
        self.sensors = tuple(sensors)
        for ev in events:
            if not (math.isfinite(ev.time) and ev.time >= 0):
                raise SpecError(f"sensor event at time {ev.time!r}", expected="a time >= 0")
            for name, _ in ev.values:
                if name not in self.sensors:
                    raise SpecError(f"unknown sensor {name!r} in a sensor event",
                                    expected="one of " + ", ".join(self.sensors)
                                    if self.sensors else "no sensor: the task has none")
        self.events = tuple(sorted(events, key=lambda e: e.time))
        self._times = [e.time for e in self.events]
        self.description = description

    def initial(self) -> dict[str, bool]:
        """The values at time 0 (after the events at time 0)."""
        return self.sensors_at(0.0)

    def sensors_at(self, time: float) -> dict[str, bool]:
        """The values after every event up to and including ``time``."""
        values = {s: False for s in self.sensors}
        for ev in self.events[: bisect.bisect_right(self._times, time + 1e-9)]:
            values.update(ev.values)
        return values


class RandomEnvironment:
    """Sensors that toggle at random at the start of every time slot.

    Parameters
    ----------
    sensors
        The sensor variables of the game.
    rng
        The generator of the toggles (used by this object only).
    toggle_probability
        The probability that a sensor toggles at the start of a slot.
    period
        The length of a slot in seconds.

    Notes
    -----
    The values of slot ``k`` are drawn when a time in slot ``k`` is first asked for, from the
    values of slot ``k - 1``; asking for an earlier time again gives the same answer.  A toggle the
    strategy does not admit (the specification's environment assumptions forbid it) is ignored
    by the executor (``strict = False``).
    """

    strict = False

    def __init__(self, sensors: Sequence[str], rng: np.random.Generator, *,
                 toggle_probability: float = 0.2, period: float = 0.5) -> None:
        if not 0.0 <= toggle_probability <= 1.0:
            raise SpecError(f"toggle probability {toggle_probability!r}",
                            expected="a number in [0, 1]")
        if not period > 0:
            raise SpecError(f"slot length {period!r}", expected="a positive number of seconds")
        self.sensors = tuple(sensors)
        self.rng = rng
        self.toggle_probability = toggle_probability
        self.period = period
        self._slots: list[tuple[bool, ...]] = [tuple(False for _ in self.sensors)]
        self.description = (f"random: each sensor toggles with probability "
                            f"{toggle_probability:g} every {period:g} s")

    def initial(self) -> dict[str, bool]:
        """All sensors false."""
        return dict(zip(self.sensors, self._slots[0]))

    def sensors_at(self, time: float) -> dict[str, bool]:
        """The values of the slot ``time`` falls in."""
        slot = int(math.floor(time / self.period + 1e-9))
        while len(self._slots) <= slot:
            last = self._slots[-1]
            flips = self.rng.random(len(self.sensors)) < self.toggle_probability
            self._slots.append(tuple(bool(v) != bool(f) for v, f in zip(last, flips)))
        return dict(zip(self.sensors, self._slots[max(slot, 0)]))


def sensor_variable(name: str, sensors: Sequence[str],
                    words: Mapping[str, str] | None = None) -> str:
    """The game variable of a sensor written as the task names it (``robot.sensor``) or as
    the game does (``robot_sensor``).

    ``words`` maps game variables to the task's names (:attr:`mrsynth.game.words.Words.names`).

    Raises
    ------
    SpecError
        When it names no sensor (the expected names are the task's).
    """
    words = dict(words or {})
    if name in sensors:
        return name
    for variable in sensors:
        if words.get(variable) == name:
            return variable
    candidate = name.replace(".", "_", 1) if "." in name else name
    if candidate in sensors:
        return candidate
    shown = [words.get(s, s) for s in sensors]
    raise SpecError(f"unknown sensor {name!r}",
                    expected="one of " + ", ".join(shown) if sensors
                    else "no sensor: the task has none")


#: Where an event file's entries are: per entry its (line, column) and those of its keys.
Positions = Sequence[tuple[tuple[int, int], Mapping[str, tuple[int, int]]]]


def parse_events(data: object, sensors: Sequence[str], *, source: str | None = None,
                 words: Mapping[str, str] | None = None, positions: Positions | None = None
                 ) -> list[SensorEvent]:
    """Sensor events from parsed YAML: a list of mappings ``{time: t, <sensor>: <bool>, ...}``.

    ``positions`` (from the composed YAML, as :func:`load_events` finds them) put the line and
    column of the entry, or of its key, into every error.

    Raises
    ------
    SpecError
        On anything else, naming the file, the line and the entry.
    """
    if data is None:
        return []
    if not isinstance(data, list):
        raise SpecError("a sensor event file is a list of events", file=source,
                        line=1 if positions is not None else None,
                        column=1 if positions is not None else None,
                        expected="entries such as - {time: 2.0, robot1.glass: true}")
    events = []
    for k, entry in enumerate(data, start=1):
        where = f"event {k}"
        here, keys = positions[k - 1] if positions is not None and k <= len(positions) \
            else ((None, None), {})

        def error(message: str, expected: str | None, key: str | None = None) -> SpecError:
            line, column = keys.get(key, here) if key is not None else here
            return SpecError(message, file=source, line=line, column=column, expected=expected)

        if not isinstance(entry, Mapping) or "time" not in entry:
            raise error(f"{where} is not a mapping with a time", "{time: 2.0, robot1.glass: true}")
        time = entry["time"]
        if isinstance(time, bool) or not isinstance(time, (int, float)):
            raise error(f"{where}: time {time!r} is not a number", "seconds, such as 2.0", "time")
        if not (math.isfinite(time) and time >= 0):
            raise error(f"{where}: sensor event at time {time!r}", "a time >= 0", "time")
        values = []
        for key, value in entry.items():
            if key == "time":
                continue
            if not isinstance(value, bool):
                raise error(f"{where}: {key} must be true or false, got {value!r}",
                            "true or false", str(key))
            try:
                values.append((sensor_variable(str(key), sensors, words), value))
            except SpecError as err:
                raise error(f"{where}: {err.message}", err.expected, str(key)) from None
        events.append(SensorEvent(float(time), tuple(values)))
    return events


def _positions(text: str) -> Positions | None:
    """The (line, column) of each entry of an event file and of each of its keys."""
    node = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(node, yaml.SequenceNode):
        return None
    out = []
    for item in node.value:
        at = (item.start_mark.line + 1, item.start_mark.column + 1)
        keys = {}
        if isinstance(item, yaml.MappingNode):
            keys = {str(key.value): (key.start_mark.line + 1, key.start_mark.column + 1)
                    for key, _ in item.value}
        out.append((at, keys))
    return out


def load_events(path: str | os.PathLike, sensors: Sequence[str],
                words: Mapping[str, str] | None = None) -> ScriptedEnvironment:
    """A :class:`ScriptedEnvironment` from a YAML event file.

    ``words`` maps the sensors' game variables to the task's names (``robot1.glass``), which
    the file may use and the errors name.

    Raises
    ------
    SpecError
        When the file is not valid YAML or not a list of events.
    OSError
        When it cannot be read.
    """
    text = Path(path).read_text(encoding="utf-8")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        raise SpecError(f"not valid YAML: {getattr(err, 'problem', err)}", file=str(path),
                        line=mark.line + 1 if mark else None,
                        column=mark.column + 1 if mark else None) from None
    events = parse_events(data, sensors, source=str(path), words=words,
                          positions=_positions(text))
    log.debug("%d sensor events from %s", len(events), path)
    return ScriptedEnvironment(sensors, events, description=f"scripted: {Path(path).name}")
