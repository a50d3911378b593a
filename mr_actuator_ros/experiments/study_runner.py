"""Where a study's chunks run: in this process, on a dask LocalCluster of this machine's cores,
or on an existing dask cluster (``scheduler`` address). The chunk results are collected by draw
index; a chunk that a dead worker lost is redone by the scheduler, and each draw is kept once.
"""
from __future__ import annotations

import os
import sys
import time
import uuid

from .study import chunks, run_chunk

CONNECT_TIMEOUT_S = 5.0
CHUNK_DRAWS_MAX = 8       # draws per task by default (docs/measurements.md: rate by chunk size)
WORKERS_TIMEOUT_S = 60.0


class SchedulerUnreachable(RuntimeError):
    """The dask scheduler did not answer within CONNECT_TIMEOUT_S."""


class Progress:
    """One line on a terminal: draws done, elapsed, ETA from the mean rate so far."""

    def __init__(self, total: int, stream=None, label: str = 'study'):
        self.total, self.done, self.t0 = total, 0, time.perf_counter()
        self.stream = stream or sys.stderr
        self.label = label

    def update(self, n: int) -> None:
        self.done += n
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.total - self.done) if self.done else float('nan')
        width = 30
        fill = int(width * self.done / self.total)
        end = '\n' if self.done >= self.total else ''
        self.stream.write(f'\r{self.label} [{"#" * fill}{"-" * (width - fill)}] '
                          f'{self.done}/{self.total} draws, {el:6.0f} s, ETA {eta:6.0f} s{end}')
        self.stream.flush()


def connect(scheduler: str, workers_timeout_s: float = WORKERS_TIMEOUT_S):
    """A dask Client on ``scheduler`` with at least one worker; SchedulerUnreachable (one line)
    if the address is malformed, the scheduler does not answer within CONNECT_TIMEOUT_S, or
    no worker joins it within ``workers_timeout_s``."""
    from distributed import Client
    try:
        client = Client(scheduler, timeout=f'{CONNECT_TIMEOUT_S}s')
    except ValueError as exc:
        raise SchedulerUnreachable(f'dask scheduler {scheduler!r}: not an address '
                                   f'({str(exc).splitlines()[0]})') from None
    except (OSError, TimeoutError) as exc:
        raise SchedulerUnreachable(f'dask scheduler {scheduler}: not reachable within '
                                   f'{CONNECT_TIMEOUT_S:g} s ({type(exc).__name__})') from None
    try:
        client.wait_for_workers(1, timeout=workers_timeout_s)
    except (TimeoutError, OSError) as exc:
        client.close()
        raise SchedulerUnreachable(f'dask scheduler {scheduler}: no worker joined within '
                                   f'{workers_timeout_s:g} s') from exc
    return client


def local_cluster(workers: int):
    """A LocalCluster of ``workers`` one-thread worker processes (numba kernels hold the GIL
    between calls: processes, not threads), and its Client."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


def auto_chunk_draws(n_draws: int, workers: int) -> int:
    """Draws per chunk: as many as give every worker a chunk, at most CHUNK_DRAWS_MAX (a chunk
    runs its draws as one batch; more draws per batch run faster, up to the memory of its
    logs)."""
    return max(1, min(CHUNK_DRAWS_MAX, -(-n_draws // max(1, workers))))


def run_chunks(spec, seed: int, n_draws: int, *, chunk_draws: int | None = None,
               workers: int | None = None, scheduler: str | None = None, client=None, pp0=None,
               progress=None, on_submitted=None) -> list:
    """Every draw of the study, sorted by index. ``workers`` 0: in this process (no dask);
    else a LocalCluster of that many workers (default: the cores this process may use);
    ``scheduler`` / ``client``: an existing cluster. ``chunk_draws``: draws per chunk (default
    :func:`auto_chunk_draws` over the worker threads present when the chunks are queued; on a
    cluster whose workers join later, give it); the results do not depend on it.
    ``on_submitted(client, futures)``: called once the chunks are queued."""
    if chunk_draws is not None and chunk_draws < 1:
        raise ValueError(f'chunk_draws: must be >= 1, got {chunk_draws}')
    in_process = client is None and scheduler is None and workers == 0
    if in_process:
        parts = chunks(n_draws, chunk_draws or CHUNK_DRAWS_MAX)
    got = {}

    def keep(rows):
        for r in rows:
            if r['draw'] in got:
                raise RuntimeError(f'draw {r["draw"]}: returned twice')
            got[r['draw']] = r
        if progress:
            progress.update(len(rows))

    if in_process:
        for p in parts:
            keep(run_chunk(spec, seed, p, pp0))
    else:
        from distributed import as_completed
        own = None
        if client is None:
            if scheduler:
                client = connect(scheduler)
            else:
                client, own = local_cluster(workers or len(os.sched_getaffinity(0)))
        futures = []
        try:
            parts = chunks(n_draws, chunk_draws or auto_chunk_draws(
                n_draws, sum(client.nthreads().values())))
            run = uuid.uuid4().hex[:8]        # two studies on one scheduler never share a key
            futures = [client.submit(run_chunk, spec, seed, p, pp0, pure=False,
                                     key=f'mr_arm-study-{run}-draws-{p[0]}-{p[-1]}')
                       for p in parts]
            if on_submitted:
                on_submitted(client, futures)
            for fut in as_completed(futures):
                keep(fut.result())
        finally:
            client.cancel([f for f in futures if not f.done()])   # after an error: stop the rest
            if own is not None or scheduler:
                client.close()
            if own is not None:
                own.close()
    missing = sorted(set(range(n_draws)) - set(got))
    if missing:
        raise RuntimeError(f'draws missing from the results: {missing[:10]}')
    return [got[i] for i in range(n_draws)]
