"""The options a strategy was made with, recorded in its file and read back.

``mrsynth synth -o`` writes, under the strategy JSON's ``"mrsynth"`` key (in ``"meta"``), the
options that turned the specification into the game (motion model, region encoding, fairness,
at most one completion per step, initial semantics) and the SHA-256 of the specification file::

    "meta": {"options": {"motion": "interleaved", "region_encoding": "onehot",
                         "fairness": "per-robot", "at_most_one_completion": true,
                         "init_semantics": "forall-exists"},
             "spec_sha256": "9f2c...", ...}

``verify``, ``simulate`` and ``show`` build the game with these options when the caller gives
none; an option given that contradicts the file is an
:class:`~mrsynth.errors.OptionsConflictError`.  A strategy without the record (slugs' own files,
or files written before it existed) is read with the caller's options or the defaults, as before.
"""

from __future__ import annotations

import logging
import os
from dataclasses import fields
from typing import Any, Mapping

from ..controller.strategy_json import load_json
from ..errors import OptionsConflictError, StrategyError
from .loading import LoadOptions, file_sha256

log = logging.getLogger(__name__)

#: The command-line flag of each :class:`~mrsynth.spec.loading.LoadOptions` field.
FLAGS = {
    "motion": "--encoding",
    "region_encoding": "--region-encoding",
    "fairness": "--fairness",
    "at_most_one_completion": "--allow-simultaneous-completion",
    "robotics_semantics": "--robotics-semantics",
}

_INIT = {False: "forall-exists", True: "robotics"}


def record(options: LoadOptions) -> dict[str, Any]:
    """The JSON form of ``options`` written into a strategy file."""
    return {"motion": options.motion, "region_encoding": options.region_encoding,
            "fairness": options.fairness,
            "at_most_one_completion": options.at_most_one_completion,
            "init_semantics": _INIT[options.robotics_semantics]}


def parse_record(data: Any, where: str) -> dict[str, Any]:
    """The :class:`~mrsynth.spec.loading.LoadOptions` field values of a recorded ``options`` object.

    Raises
    ------
    StrategyError
        The record is not an object of the expected keys and values.
    """
    if not isinstance(data, dict):
        raise StrategyError(f"{where}: the recorded options must be an object")
    out: dict[str, Any] = {}
    for key in ("motion", "region_encoding", "fairness"):
        if key in data:
            if not isinstance(data[key], str):
                raise StrategyError(f"{where}: recorded option {key} must be a string")
            out[key] = data[key]
    if "at_most_one_completion" in data:
        if not isinstance(data["at_most_one_completion"], bool):
            raise StrategyError(f"{where}: recorded at_most_one_completion must be true or false")
        out["at_most_one_completion"] = data["at_most_one_completion"]
    if "init_semantics" in data:
        semantics = {v: k for k, v in _INIT.items()}
        if data["init_semantics"] not in semantics:
            raise StrategyError(f"{where}: unknown recorded init_semantics "
                                f"{data['init_semantics']!r} (expected forall-exists or robotics)")
        out["robotics_semantics"] = semantics[data["init_semantics"]]
    return out


def stamp(strategy, bitgame) -> None:
    """Record in ``strategy.meta`` the options and the spec hash ``bitgame`` was loaded with.

    Does nothing for a game not made by :func:`mrsynth.spec.loading.load_bitgame`.
    """
    options = bitgame.meta.get("load_options")
    if isinstance(options, LoadOptions):
        strategy.meta["options"] = record(options)
    if bitgame.meta.get("spec_sha256"):
        strategy.meta["spec_sha256"] = bitgame.meta["spec_sha256"]


def read_record(strategy_path: str | os.PathLike) -> tuple[dict[str, Any] | None, str | None]:
    """The recorded options (as field values) and spec hash of a strategy file; ``None`` for each
    that the file does not record.

    Raises
    ------
    StrategyError
        The file cannot be read, is not JSON, or its record is malformed.
    """
    data, where = load_json(strategy_path)
    extra = data.get("mrsynth") if isinstance(data, dict) else None
    meta = extra.get("meta") if isinstance(extra, dict) else None
    if not isinstance(meta, dict):
        return None, None
    options = parse_record(meta["options"], where) if "options" in meta else None
    digest = meta.get("spec_sha256")
    return options, digest if isinstance(digest, str) else None


def _describe(name: str, value: Any) -> str:
    if name == "at_most_one_completion":
        return "at most one completion per step" if value else FLAGS[name]
    if name == "robotics_semantics":
        return FLAGS[name] if value else "the default initial semantics (forall-exists)"
    return f"{FLAGS[name]} {value}"


def merge(given: Mapping[str, Any], recorded: Mapping[str, Any] | None, *,
          source: str = "the strategy") -> LoadOptions:
    """The options to load a game with: ``given`` where set, else ``recorded``, else the defaults.

    Parameters
    ----------
    given
        :class:`~mrsynth.spec.loading.LoadOptions` field -> value, ``None`` for "not given".
    recorded
        What the strategy file records (:func:`read_record`), or ``None``.
    source
        How to name the strategy file in an error.

    Raises
    ------
    OptionsConflictError
        A given option differs from the recorded one.
    """
    unknown = set(given) - set(FLAGS)
    if unknown:
        raise OptionsConflictError(f"unknown load options {sorted(unknown)}")
    values: dict[str, Any] = {}
    for f in fields(LoadOptions):
        mine = given.get(f.name)
        theirs = (recorded or {}).get(f.name)
        if mine is not None and theirs is not None and mine != theirs:
            raise OptionsConflictError(
                f"{source} was made with {_describe(f.name, theirs)}; "
                f"{_describe(f.name, mine)} contradicts it (leave the option out to use the "
                f"file's, or make the strategy again)")
        if mine is not None:
            values[f.name] = mine
        elif theirs is not None:
            values[f.name] = theirs
    return LoadOptions(**values)


def check_spec_hash(spec_path: str | os.PathLike, digest: str | None, *,
                    source: str = "the strategy") -> bool:
    """Whether the spec file still has the recorded hash (``True`` when none is recorded); logs a
    warning when it does not."""
    if digest is None:
        return True
    try:
        now = file_sha256(spec_path)
    except OSError:
        return True  # the loader reports an unreadable file
    if now != digest:
        log.warning("%s was made from a file with different contents than %s (the SHA-256 "
                    "it records differs): check that it belongs to this specification",
                    source, spec_path)
        return False
    return True
