"""Where a sweep's runs are carried out: here one at a time, an embedded Dask cluster, or a
running one.

:func:`connect` gives a :class:`distributed.Client` (or ``None`` for the serial path): with a
scheduler address it joins that cluster; with ``workers`` > 0 it starts a
:class:`distributed.LocalCluster` of that many worker processes with one thread each, listening
on 127.0.0.1 only.  The embedded cluster's scheduler gives up on a run at the first death of the
worker running it (``allowed-failures`` 0), so that :func:`mrsynth.comparison.sweep.run_sweep`,
which starts such a run once more, decides alone how often a run is retried (a running cluster's
scheduler keeps its own ``allowed-failures``, 3 by Dask's default, before the sweep's one more
start); the workers have no memory limit of their own, since each run's process has its own
(``RLIMIT_AS``).

Examples
--------
>>> with connect(workers=2) as client:                          # doctest: +SKIP
...     print(describe(client))
local cluster of 2 worker processes, scheduler tcp://127.0.0.1:40123; dashboard off (bokeh ...)
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import os
from typing import Iterator

from ..errors import MrsynthError

log = logging.getLogger(__name__)

#: the host the embedded cluster listens on
LOCALHOST = "127.0.0.1"


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def has_dashboard() -> bool:
    """Whether Dask's dashboard can run here (it needs bokeh)."""
    return importlib.util.find_spec("bokeh") is not None


def local_cluster(workers: int):
    """Start a :class:`distributed.LocalCluster` of ``workers`` processes on 127.0.0.1."""
    import dask
    from distributed import LocalCluster

    if workers < 1:
        raise MrsynthError("a local cluster needs at least one worker")
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            host=LOCALHOST, memory_limit=0,
                            dashboard_address=f"{LOCALHOST}:0")


@contextlib.contextmanager
def connect(*, workers: int, scheduler: str | None = None) -> Iterator:
    """A client of the cluster to run on, ``None`` for one run at a time in this process.

    Parameters
    ----------
    workers
        Worker processes of an embedded local cluster; 0 for none (runs one at a time here).
        Ignored with ``scheduler``.
    scheduler
        Address of a running Dask scheduler (``tcp://host:8786``) to use instead.

    Raises
    ------
    MrsynthError
        For a negative number of workers, or a scheduler that cannot be reached.
    """
    if workers < 0:
        raise MrsynthError(f"--workers must be 0 (one run at a time here) or more, not {workers}")
    if scheduler is None and workers == 0:
        yield None
        return
    from distributed import Client

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, ValueError) as err:
            raise MrsynthError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
        with client:
            yield client
        return
    with local_cluster(workers) as cluster, Client(cluster) as client:
        yield client


def quiet_dask() -> None:
    """Show Dask's own messages from warnings up only, unless logging is at ``INFO`` or below
    (for command lines: Dask logs every worker's start and stop at ``INFO``)."""
    import distributed  # noqa: F401 - sets its loggers' levels when first imported

    if not logging.getLogger().isEnabledFor(logging.INFO):
        logging.getLogger("distributed").setLevel(logging.WARNING)


def describe(client) -> str:
    """One line saying where the runs go, with the dashboard's address or why there is none."""
    if client is None:
        return "runs one at a time in this process's children (no cluster)"
    info = client.scheduler_info()
    n = len(info.get("workers", {}))
    cluster = getattr(client, "cluster", None)
    if cluster is not None:
        where = f"local cluster of {n} worker processes, scheduler {client.scheduler.address}"
        if has_dashboard():
            return f"{where}; dashboard {client.dashboard_link}"
        return f"{where}; dashboard off (bokeh is not installed)"
    return f"Dask scheduler {client.scheduler.address} with {n} workers"
