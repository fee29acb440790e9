"""The engine of a sweep: a ``dask.distributed`` ``LocalCluster`` of worker processes, or an
existing cluster (``dask scheduler`` / ``dask worker``) by its address.

Dask is imported inside the functions that need it, so ``import antiswing`` stays light.
"""

from __future__ import annotations

import importlib
import logging
import multiprocessing
import os
import re
import sys
import warnings
from dataclasses import dataclass
from typing import Any

from antiswing.campaigns.cases import warm_worker
from antiswing.errors import AntiswingError

__all__ = ["CONNECT_TIMEOUT_S", "Engine", "start_engine"]

#: Seconds to wait for an existing scheduler before giving up.
CONNECT_TIMEOUT_S = 5.0
_ADDRESS = re.compile(r"^(tcp|tls|inproc|ws|wss)://[^\s/]+$")


@dataclass
class Engine:
    """A Dask client, the local cluster it runs on (None for an existing scheduler), the
    engine's name and its worker threads."""

    client: Any
    cluster: Any
    name: str
    workers: int

    def close(self) -> None:
        """Close the client and the local cluster."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


#: A local cluster's housekeeping, made rarer: each of its processes otherwise wakes every 20 ms
#: (the event loop's health tick), 100 ms (the memory monitor), 500 ms (the system monitor) and
#: samples its stack every 10 ms (the profiler); idle, the cluster took 9 % of a core
#: (measured with psutil over 6 s: 0.27 s in the client and scheduler process, 0.15 s in each
#: worker), 1.5 % with these. None of them changes what a task computes.
_QUIET: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.worker.memory.monitor-interval": "500ms",
    "distributed.scheduler.work-stealing": False,  # the tasks wait on the scheduler's queue
}


def start_engine(workers: int | None, scheduler: str | None) -> Engine:
    """A local cluster of ``workers`` processes (default: the cores), or a client of the
    scheduler at ``scheduler``.

    Raises
    ------
    AntiswingError
        A bad address, an unreachable scheduler, a scheduler without workers.
    """
    dist: Any = importlib.import_module("dask.distributed")  # untyped; imported only here
    Client, LocalCluster = dist.Client, dist.LocalCluster

    if scheduler is not None:
        if not _ADDRESS.match(scheduler):
            raise AntiswingError(
                f"--scheduler takes an address such as tcp://HOST:PORT, got {scheduler!r}"
            )
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise AntiswingError(
                f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_TIMEOUT_S:g} s "
                f"({type(e).__name__}); start one with `dask scheduler` (docs/campaigns.md)"
            ) from None
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S * 6)
        except (OSError, TimeoutError):
            client.close()
            raise AntiswingError(
                f"the Dask scheduler at {scheduler} has no workers; start some with "
                f"`dask worker {scheduler}`"
            ) from None
        n = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        return Engine(client, None, f"dask.distributed {scheduler}", n)
    n = (os.cpu_count() or 1) if workers is None else workers
    # On Linux the worker processes are forked from this one once its planner is warm: they
    # start in about 0.1 s instead of the 2-5 s of a fresh interpreter importing numpy, numba
    # and antiswing (measured in benchmarks/bench_sweep.py's start-up line).
    fork = sys.platform == "linux" and "fork" in multiprocessing.get_all_start_methods()
    if fork:
        warm_worker()
    config = {
        "distributed.worker.multiprocessing-method": "fork" if fork else "spawn",
        **_QUIET,
    }
    with importlib.import_module("dask").config.set(config), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*fork.*", category=DeprecationWarning)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: never the default 8787 another cluster holds
            silence_logs=logging.ERROR,
        )
    client = Client(cluster, set_as_default=False)
    return Engine(client, cluster, "dask.distributed LocalCluster", n)
