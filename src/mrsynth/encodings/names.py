"""The names of the game variables a motion encoding makes; other modules rely on them.

=====================  ==============================  =====================================
variable               motion                          meaning
=====================  ==============================  =====================================
``c_<robot>``          interleaved (environment)       the region the robot is sensed in
``a_<robot>``          interleaved (system)            the region the robot is activating
``loc_<robot>``        one-at-a-time (system)          the region the robot is in
``<robot>_<sensor>``   both (environment, Boolean)     a sensor of the robot
``<robot>_<action>``   both (system, Boolean)          an action of the robot
=====================  ==============================  =====================================

Region variables are enumerations ``Domain(0, |R| - 1, labels=region names)`` in workspace order.
"""

from __future__ import annotations

from typing import Iterable


def sensed(robot: str) -> str:
    """The environment's region variable of ``robot`` under interleaved motion: ``c_<robot>``."""
    return f"c_{robot}"


def activation(robot: str) -> str:
    """The system's region variable of ``robot`` under interleaved motion: ``a_<robot>``."""
    return f"a_{robot}"


def location(robot: str) -> str:
    """The system's region variable of ``robot`` under one-at-a-time motion: ``loc_<robot>``."""
    return f"loc_{robot}"


def proposition(robot: str, name: str) -> str:
    """The Boolean variable of a sensor or an action of ``robot``: ``<robot>_<name>``."""
    return f"{robot}_{name}"


def robot_variables(robot: str, sensors: Iterable[str], actions: Iterable[str]) -> list[str]:
    """Every variable name either motion encoding may make for one robot."""
    return ([sensed(robot), activation(robot), location(robot)]
            + [proposition(robot, n) for n in (*sensors, *actions)])
