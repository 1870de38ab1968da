"""The same games under several encodings and solvers: result rows and tables.

:func:`~mrsynth.comparison.specs.plan` lists every combination of specs (files or in-memory tasks
such as :func:`~mrsynth.comparison.families.patrol`), motion encodings, region encodings and solvers;
:func:`~mrsynth.comparison.runner.run_all` carries each out in a child process of its own, under a
time and a memory limit, and verifies every controller; :mod:`~mrsynth.comparison.rows` renders the
rows as Markdown, CSV or JSON and finds disagreements between solvers.
:func:`~mrsynth.comparison.sweep.run_sweep` carries out many runs on a Dask cluster
(:func:`~mrsynth.comparison.cluster.connect`) or one at a time, appending every row to a results
file (:mod:`~mrsynth.comparison.results_file`) as it arrives, so that a sweep can be resumed.  The solvers are mrsynth's
back ends and, where installed, the peers omega (:mod:`~mrsynth.comparison.omega_peer`) and slugs
(:mod:`~mrsynth.comparison.slugs_peer`).

Examples
--------
>>> from mrsynth.comparison import Limits, Spec, plan, run_all, to_markdown   # doctest: +SKIP
>>> runs = plan([Spec.parse("examples/example2.yaml")], motions=["interleaved"],
...             region_encodings=["binary"], backends=["pysat"])          # doctest: +SKIP
>>> print(to_markdown(run_all(runs, Limits(timeout=60))))                 # doctest: +SKIP
"""

from .backends import BACKENDS, DEFAULT_BACKENDS, PEERS
from .rows import (Disagreement, Row, disagreements, render, to_csv, to_json, to_markdown,
                   verification_failures)
from .runner import Limits, run_all, run_one
from .specs import NO_MOTION, Run, Spec, plan
from .sweep import Job, run_sweep

__all__ = ["BACKENDS", "DEFAULT_BACKENDS", "Disagreement", "Job", "Limits", "NO_MOTION", "PEERS",
           "Row", "Run", "Spec", "disagreements", "plan", "render", "run_all", "run_one",
           "run_sweep", "to_csv", "to_json", "to_markdown", "verification_failures"]
