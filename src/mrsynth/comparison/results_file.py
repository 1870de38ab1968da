"""A sweep's results file: one CSV line per finished run, appended the moment the run ends.

The columns are a row's (:data:`mrsynth.comparison.rows.COLUMNS`, so
:func:`mrsynth.comparison.rows.from_csv` reads the file back) and the run's provenance
(:data:`PROVENANCE`): the run's key (what a resumed sweep matches on), the spec's content hash,
the options (encoding options, limits, tag), the commit of the code that ran it, the machine it
ran on, how many times it was started, and when it finished.  Every line is written and flushed
on its own, so an interrupted sweep loses only the runs that were still going; a line cut short
by the interruption is dropped when the file is opened to resume.

Examples
--------
>>> from mrsynth.comparison.rows import Row
>>> f = ResultsFile(tmp / "runs.csv")                                   # doctest: +SKIP
>>> f.start(resume=False)                                               # doctest: +SKIP
{}
>>> f.append(Row("ex.yaml", "interleaved", "binary", "pysat"), {"run": "ab12"})  # doctest: +SKIP
>>> list(f.start(resume=True))                                          # doctest: +SKIP
['ab12']
"""

from __future__ import annotations

import csv
import datetime
import functools
import io
import json
import os
import platform
import subprocess
from pathlib import Path
from typing import Any, Iterable, Mapping

import mrsynth

from ..errors import MrsynthError
from .rows import COLUMNS, Row, csv_record, from_csv_record

#: the provenance columns after a row's own
PROVENANCE = ("run", "spec_hash", "options", "commit", "machine", "attempts", "finished")
#: every column of a results file
FILE_COLUMNS = COLUMNS + PROVENANCE


def machine() -> str:
    """This machine: host name, CPU count, system (``node (N CPUs, Linux x86_64)``)."""
    u = platform.uname()
    return f"{u.node} ({os.cpu_count()} CPUs, {u.system} {u.machine})"


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """The git commit of the mrsynth source that runs, with ``+dirty`` for uncommitted changes
    to it; the package version when the source is not a git checkout."""

    source = Path(mrsynth.__file__).resolve().parent

    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], cwd=source, capture_output=True, text=True,
                                  check=False, timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    commit = git("rev-parse", "--short", "HEAD")
    if not commit:
        return f"mrsynth {getattr(mrsynth, '__version__', '?')}"
    return commit + ("+dirty" if git("status", "--porcelain", "--", ".") else "")


def now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


class ResultsFile:
    """The CSV file a sweep appends its rows to.

    Parameters
    ----------
    path
        Where the file is (its folder is created).
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)

    def start(self, *, resume: bool) -> dict[str, tuple[Row, dict[str, str]]]:
        """Open the file for a sweep; the rows already there, by run key, with their provenance.

        Without ``resume`` the file is started afresh (a header only).  With it, the rows
        already there are kept (a last line cut short is dropped) and returned.

        Raises
        ------
        MrsynthError
            When resuming from a file that is not a results file.
        """
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not resume or not self.path.exists() or not self.path.read_text().strip():
            self._write([])
            return {}
        text = self.path.read_text()
        if not text.endswith("\n"):  # the last line was being written when the sweep stopped
            text = text[:text.rfind("\n") + 1]
            self.path.write_text(text)
        reader = csv.DictReader(io.StringIO(text))
        if reader.fieldnames is None or "run" not in reader.fieldnames:
            raise MrsynthError(f"{self.path}: not a sweep's results file (no 'run' column); "
                               f"start a new one (without --resume) or name another file")
        out: dict[str, tuple[Row, dict[str, str]]] = {}
        for record in reader:
            provenance = {k: record.get(k) or "" for k in PROVENANCE}
            out[provenance["run"]] = (from_csv_record(record), provenance)
        return out

    def append(self, row: Row, provenance: Mapping[str, Any]) -> None:
        """Add ``row`` with its provenance as a line, written through to the disk."""
        with self.path.open("a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=FILE_COLUMNS, lineterminator="\n").writerow(
                self._record(row, provenance))
            fh.flush()
            os.fsync(fh.fileno())

    def tidy(self, order: Iterable[str]) -> None:
        """Rewrite the file with its lines in the order of the run keys ``order`` (lines of
        other runs last, as they were), replacing it in one step."""
        rows = self.start(resume=True)
        rank = {key: n for n, key in enumerate(order)}
        keys = sorted(rows, key=lambda k: rank.get(k, len(rank)))
        self._write([self._record(*rows[k]) for k in keys])

    def rows(self) -> list[Row]:
        """The rows in the file, in its order."""
        return [row for row, _ in self.start(resume=True).values()]

    @staticmethod
    def _record(row: Row, provenance: Mapping[str, Any]) -> dict[str, str]:
        record = csv_record(row)
        for k in PROVENANCE:
            v = provenance.get(k, "")
            record[k] = json.dumps(v, sort_keys=True) if isinstance(v, dict) else str(v)
        return record

    def _write(self, records: list[dict[str, str]]) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=FILE_COLUMNS, lineterminator="\n")
            writer.writeheader()
            writer.writerows(records)
        os.replace(tmp, self.path)
