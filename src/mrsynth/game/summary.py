"""One-line texts and HTML tables of games, for ``repr`` and Jupyter (``_repr_html_``).

The functions read a :class:`~mrsynth.game.game.Game` or a
:class:`~mrsynth.game.bits.BitGame` by their attributes, so that both classes can use them
without an import circle.
"""

from __future__ import annotations

import html
from typing import Any, Iterable


def html_table(title: str, rows: Iterable[tuple[str, Any]]) -> str:
    """A two-column HTML table with a caption (escaped)."""
    body = "".join(f"<tr><th style=\"text-align:left\">{html.escape(str(k))}</th>"
                   f"<td style=\"text-align:left\">{html.escape(str(v))}</td></tr>"
                   for k, v in rows)
    return f"<table><caption>{html.escape(title)}</caption>{body}</table>"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def game_facts(game) -> list[tuple[str, Any]]:
    """What a finite-domain game is: its origin, variables and parts."""
    meta = game.meta
    rows: list[tuple[str, Any]] = []
    if meta.get("motion"):
        rows.append(("motion", meta["motion"]))
    if meta.get("robots"):
        rows.append(("robots", ", ".join(meta["robots"])))
    if meta.get("regions"):
        rows.append(("regions", len(meta["regions"])))
    rows.append(("inputs", ", ".join(v.name for v in game.inputs) or "-"))
    rows.append(("outputs", ", ".join(v.name for v in game.outputs) or "-"))
    for part in ("env_init", "env_safety", "env_liveness", "sys_init", "sys_safety",
                 "sys_liveness"):
        rows.append((part, _plural(len(getattr(game, part)), "formula")))
    rows.append(("initial semantics", game.init_semantics.value))
    return rows


def game_line(game) -> str:
    """``Game('example2', interleaved: 2 robots, 6 regions; 5 variables; goals 0 env, 1 sys)``."""
    meta = game.meta
    head = [f"{meta['motion']}:"] if meta.get("motion") else []
    if meta.get("robots"):
        head.append(_plural(len(meta["robots"]), "robot") + ",")
    if meta.get("regions"):
        head.append(_plural(len(meta["regions"]), "region") + ";")
    return (f"Game({game.name!r}, {' '.join(head + [''])}{_plural(len(game.variables), 'variable')}"
            f" ({len(game.inputs)} env, {len(game.outputs)} sys); goals "
            f"{len(game.env_liveness)} env, {len(game.sys_liveness)} sys)")


def bitgame_line(bitgame) -> str:
    """``BitGame('example2', interleaved, binary regions: ... 13 state bits ...)``."""
    src = bitgame.source
    meta = src.meta
    what = ", ".join(x for x in (meta.get("motion"), f"{bitgame.encoding} "
                                 + ("regions" if meta.get("motion") else "integers")) if x)
    parts = []
    if meta.get("robots"):
        parts.append(_plural(len(meta["robots"]), "robot"))
    if meta.get("regions"):
        parts.append(_plural(len(meta["regions"]), "region"))
    parts.append(_plural(len(src.variables), "variable"))
    parts.append(f"{len(bitgame.state_bits)} state bits ({len(bitgame.input_bits)} env, "
                 f"{len(bitgame.output_bits)} sys)")
    parts.append(f"goals {len(src.env_liveness)} env, {len(src.sys_liveness)} sys")
    return f"BitGame({src.name!r}, {what}: {', '.join(parts)})"


def bitgame_facts(bitgame) -> list[tuple[str, Any]]:
    rows = game_facts(bitgame.source)
    rows.insert(1 if bitgame.source.meta.get("motion") else 0,
                ("region encoding", bitgame.encoding))
    rows.append(("state bits", f"{len(bitgame.state_bits)} ({len(bitgame.input_bits)} env, "
                               f"{len(bitgame.output_bits)} sys)"))
    if bitgame.meta.get("spec_file"):
        rows.append(("file", bitgame.meta["spec_file"]))
    return rows
