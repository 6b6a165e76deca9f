"""Chunks as Dask tasks: an embedded LocalCluster or an existing scheduler.

Each chunk is submitted as one task with ``retries``; if a worker dies while
it holds a chunk, the scheduler hands that chunk to another worker, so a
killed worker costs time but no results. The client writes each chunk as it
completes (``as_completed``), and holds at most a bounded number of chunks
in flight, so memory does not grow with the size of the sweep.
"""

from __future__ import annotations

from ..errors import InputError

MAX_IN_FLIGHT_PER_WORKER = 4


def _task(plan, start, inputs):
    from .chunks import run_chunk

    return run_chunk(plan, start, inputs, threads=1)


def connect(scheduler: str | None, workers: int | None):
    """A distributed Client (and the cluster it owns, or None)."""
    import os

    from distributed import Client, LocalCluster

    from .runner import CONNECT_TIMEOUT_S

    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError("--scheduler", scheduler, f"cannot reach a Dask scheduler there within "
                             f"{CONNECT_TIMEOUT_S} s ({type(exc).__name__})") from None
        return client, None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)
    return Client(cluster, set_as_default=False), cluster


def run_on_dask(spec, plan, inputs, todo, finished, client=None, workers=None):
    """Run chunks ``todo`` on ``client`` (a (Client, cluster) pair) or on a new LocalCluster."""
    from distributed import as_completed

    from .runner import TASK_RETRIES, chunk_inputs

    own = client is None
    client, cluster = connect(None, workers) if own else client
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or (workers or 1))
        limit = MAX_IN_FLIGHT_PER_WORKER * n_workers
        plan_f = client.scatter(plan, broadcast=True)
        pending = list(todo)
        futures = {}

        def submit(i):
            start, inp = chunk_inputs(spec, inputs, i)
            fut = client.submit(_task, plan_f, start, inp, key=f"reliefsim-chunk-{spec.token}-{i}",
                                retries=TASK_RETRIES, pure=False)
            futures[fut.key] = i
            return fut

        queue = as_completed([submit(pending.pop(0)) for _ in range(min(limit, len(pending)))], loop=client.loop)
        for fut in queue:
            i = futures.pop(fut.key)
            table = fut.result()
            fut.release()
            finished(i, table)
            if pending:
                queue.add(submit(pending.pop(0)))
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
