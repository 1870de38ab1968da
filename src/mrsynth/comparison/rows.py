"""Result rows of a comparison, the checks across them, and their Markdown, CSV and JSON forms.

Examples
--------
>>> a = Row("ex.yaml", "interleaved", "binary", "pysat", status=REALIZABLE, seconds=0.5)
>>> b = Row("ex.yaml", "interleaved", "binary", "z3", status=UNREALIZABLE, seconds=0.7)
>>> [d.backends for d in disagreements([a, b])]
[{'pysat': True, 'z3': False}]
>>> print(to_markdown([a]).splitlines()[2])
| ex.yaml | interleaved | binary | pysat | REALIZABLE | 0.500 | - | - | - | - |
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Iterable, Sequence

from ..errors import MrsynthError

REALIZABLE, UNREALIZABLE = "realizable", "unrealizable"
TIMEOUT, TOO_LARGE, OUT_OF_MEMORY, ERROR = "timeout", "too large", "out of memory", "error"
#: a run not carried out (a sweep skips what a smaller instance already could not finish)
SKIPPED = "skipped"
#: every status a row can have
STATUSES = (REALIZABLE, UNREALIZABLE, TIMEOUT, TOO_LARGE, OUT_OF_MEMORY, ERROR, SKIPPED)

#: work figures shown first in the Markdown table's work column, when a back end reports them
WORK_KEYS = ("states", "transitions", "cpre_calls", "sat_calls", "losing_cubes",
             "answered_cubes", "bdd_nodes", "memory_bits")


@dataclass
class Row:
    """What one run gave.

    Attributes
    ----------
    spec, encoding, region_encoding, backend
        What was solved and by what (``encoding`` is ``-`` for slugs files).
    status
        One of :data:`STATUSES`.
    seconds
        The solver's own time (building its data, the fixpoint, the strategy), measured in the
        child process; ``None`` unless it finished.
    strategy_states, strategy_kind
        Size and kind (``strategy`` or ``counterstrategy``) of the controller, when built; a
        strategy's size is after minimisation (:mod:`mrsynth.controller.minimize`), the size as extracted
        is ``stats['strategy_states_unminimized']``.
    state_bits, input_bits, output_bits
        The bit-level game's size.
    stats
        The back end's work figures (solver calls, cubes, explicit states, BDD nodes, ...).
    verified
        ``True``/``False`` from :func:`mrsynth.verifier.verify`, ``"timeout"`` when the check ran
        out of time, ``None`` when nothing was checked.
    verify_seconds
        Time of the check.
    bounded_states, bounded_memory
        The controller found by bounded synthesis, when that column was asked for: its
        explicit size (comparable to ``strategy_states``) and its number of memory states (the
        smallest possible); ``bounded_states`` says ``timeout`` or ``none`` when there is no
        controller.
    message
        Why a run failed, or what else is worth knowing.
    """

    spec: str
    encoding: str
    region_encoding: str
    backend: str
    status: str = ERROR
    seconds: float | None = None
    strategy_states: int | None = None
    strategy_kind: str | None = None
    state_bits: int | None = None
    input_bits: int | None = None
    output_bits: int | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    verified: bool | str | None = None
    verify_seconds: float | None = None
    bounded_states: int | str | None = None
    bounded_memory: int | None = None
    message: str = ""

    @property
    def realizable(self) -> bool | None:
        """The answer, ``None`` when the run gave none."""
        return {REALIZABLE: True, UNREALIZABLE: False}.get(self.status)

    @property
    def game_key(self) -> tuple[str, str, str]:
        return (self.spec, self.encoding, self.region_encoding)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["realizable"] = self.realizable
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Row":
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


# ---------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class Disagreement:
    """Two or more solvers (or region encodings) answered the same question differently."""

    spec: str
    encoding: str
    region_encoding: str
    backends: dict[str, bool]

    def __str__(self) -> str:
        answers = ", ".join(f"{b}: {'realizable' if r else 'unrealizable'}"
                            for b, r in self.backends.items())
        return (f"DISAGREEMENT on {self.spec} ({self.encoding}, {self.region_encoding} "
                f"regions): {answers}")


def disagreements(rows: Iterable[Row], *, across_region_encodings: bool = True
                  ) -> list[Disagreement]:
    """The games on which the solvers' answers differ.

    Rows are grouped by (spec, encoding, region encoding); with ``across_region_encodings``
    also by (spec, encoding) alone, since both region encodings must give the same answer
    (SEMANTICS.md section 2c), reported with region encoding ``*`` and solvers named
    ``solver/regions``.
    """
    rows = [r for r in rows if r.realizable is not None]
    out: list[Disagreement] = []
    groups: dict[tuple, dict[str, bool]] = {}
    for r in rows:
        groups.setdefault(r.game_key, {})[r.backend] = r.realizable
    for (spec, enc, regions), answers in groups.items():
        if len(set(answers.values())) > 1:
            out.append(Disagreement(spec, enc, regions, answers))
    if across_region_encodings:
        wide: dict[tuple, dict[str, bool]] = {}
        for r in rows:
            wide.setdefault((r.spec, r.encoding), {})[f"{r.backend}/{r.region_encoding}"] = \
                r.realizable
        flagged = {(d.spec, d.encoding) for d in out}
        for (spec, enc), answers in wide.items():
            if len(set(answers.values())) > 1 and (spec, enc) not in flagged:
                out.append(Disagreement(spec, enc, "*", answers))
    return out


def verification_failures(rows: Iterable[Row]) -> list[Row]:
    """The rows whose controller the independent checker rejected."""
    return [r for r in rows if r.verified is False]


# ---------------------------------------------------------------------------- rendering

COLUMNS = ("spec", "encoding", "region_encoding", "backend", "status", "realizable", "seconds",
           "strategy_states", "strategy_kind", "state_bits", "input_bits", "output_bits",
           "verified", "verify_seconds", "bounded_states", "bounded_memory", "stats", "message")


def work_summary(stats: dict[str, Any], *, limit: int = 4) -> str:
    """A few of a back end's work figures, ``key=value`` separated by spaces."""
    flat = {k: v for k, v in stats.items() if isinstance(v, (int, float)) and
            not isinstance(v, bool)}
    keys = [k for k in WORK_KEYS if k in flat] + sorted(k for k in flat if k not in WORK_KEYS)
    return " ".join(f"{k}={_num(flat[k])}" for k in keys[:limit]) or "-"


def _num(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def answer_text(row: Row) -> str:
    """``REALIZABLE``/``UNREALIZABLE``, or the failure status (an error with its message)."""
    if row.realizable is not None:
        return row.status.upper()
    if row.status == ERROR and row.message:
        short = row.message if len(row.message) <= 60 else row.message[:57] + "..."
        return f"error: {short}"
    return row.status


def verified_text(row: Row) -> str:
    return {True: "yes", False: "NO", None: "-"}.get(row.verified, str(row.verified))


def _cell(v, digits: int = 3) -> str:
    if v is None or v == "":
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v).replace("|", "\\|")


def to_markdown(rows: Sequence[Row], *, bounded: bool = False) -> str:
    """A GitHub Markdown table, one line per row."""
    head = ["spec", "encoding", "regions", "back end", "result", "seconds", "strategy states",
            "state bits", "work", "verified"]
    if bounded:
        head.append("bounded (memory, states)")
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        states = (f"{r.strategy_states}" + (" (counter)" if r.strategy_kind == "counterstrategy"
                                            else "")) if r.strategy_states is not None else None
        cells = [r.spec, r.encoding, r.region_encoding, r.backend, answer_text(r), r.seconds,
                 states, r.state_bits, work_summary(r.stats) if r.stats else None,
                 verified_text(r)]
        if bounded:
            cells.append(f"{r.bounded_memory}, {r.bounded_states}" if r.bounded_memory is not None
                         else r.bounded_states)
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def to_csv(rows: Sequence[Row]) -> str:
    """CSV with the columns of :data:`COLUMNS` (``stats`` as a JSON object)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow(csv_record(r))
    return buf.getvalue()


def csv_record(row: Row) -> dict[str, str]:
    """The row as the cells of :data:`COLUMNS` (``stats`` as a JSON object, ``None`` empty)."""
    d = row.to_dict()
    d["stats"] = json.dumps(d["stats"], sort_keys=True, default=str)
    return {k: ("" if d[k] is None else d[k]) for k in COLUMNS}


def from_csv_record(record: dict[str, str]) -> Row:
    """A row back from :func:`csv_record`'s cells (cells of other columns are ignored)."""
    names = {f.name for f in fields(Row)}
    return Row(**{k: _parse_cell(k, v) for k, v in record.items() if k in names})


def _parse_cell(name: str, text: str):
    if text == "":
        return {"stats": {}, "message": ""}.get(name)
    if name in ("seconds", "verify_seconds"):
        return float(text)
    if name in ("strategy_states", "state_bits", "input_bits", "output_bits", "bounded_memory"):
        return int(text)
    if name == "bounded_states":
        return int(text) if text.isdigit() else text
    if name == "verified":
        return {"True": True, "False": False}.get(text, text)
    if name == "stats":
        return json.loads(text)
    return text


def from_csv(text: str) -> list[Row]:
    """Rows back from :func:`to_csv`'s text."""
    return [from_csv_record(record) for record in csv.DictReader(io.StringIO(text))]


def to_json(rows: Sequence[Row]) -> str:
    """A JSON list of row objects."""
    return json.dumps([r.to_dict() for r in rows], indent=1, sort_keys=True, default=str) + "\n"


def render(rows: Sequence[Row], fmt: str, **kwargs) -> str:
    """Rows in format ``markdown``, ``csv`` or ``json``."""
    if fmt == "markdown":
        return to_markdown(rows, **kwargs)
    if fmt == "csv":
        return to_csv(rows)
    if fmt == "json":
        return to_json(rows)
    raise MrsynthError(f"unknown format {fmt!r} (choose from {', '.join(FORMATS)})")


FORMATS = ("markdown", "csv", "json")
