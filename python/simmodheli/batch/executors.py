"""Where the chunks of a batch run: in this thread, on the C++ thread pool, in worker
processes, or on a Dask cluster.

A batch is cut into chunks of consecutive cases (:func:`chunks`); one task runs one
chunk with ``task(spec, start, stop, threads=1, progress=None)`` (``threads`` a count or
a ``_core.ThreadPool``) and returns its results as a dict of arrays, cases first. The
task builds what it needs (models, controller) once per chunk, and what it computes for
a case depends on that case alone, never on the chunk it is in, so that the results are
the same whatever the executor and the chunking. The results come back in case order
(:func:`run_chunks`).

Executors:

* ``"serial"``: every chunk in the calling thread, one case after another.
* ``"threads"`` (default): the chunks one after another, the cases of each on the C++
  thread pool (``threads`` workers, the GIL released); a task that comes in two stages
  (``task.prepare(spec, start, stop)`` in Python, ``task.complete(spec, prepared,
  threads, progress)`` around the C++ call) has the next chunk prepared while the pool
  runs the current one.
* ``"processes"``: a ``concurrent.futures.ProcessPoolExecutor`` (forkserver start, one
  worker per core by default), each worker running its chunk serially.
* a ``dask.distributed.Client``: one Dask task per chunk, the specification scattered to
  the workers once; each task runs serially (``threads_per_worker`` workers of a Dask
  worker run tasks in parallel).
* any other ``concurrent.futures.Executor`` (e.g. a ``ProcessPoolExecutor`` you keep
  between calls): one future per chunk.
"""
from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing
import os
import pickle
import sys
import threading
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core

EXECUTORS = ("serial", "threads", "processes")

Chunk = Tuple[int, int]
Task = Callable[..., Dict[str, Any]]


def default_workers() -> int:
    """The number of cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover (not Linux)
        return max(1, os.cpu_count() or 1)


def chunks(n: int, chunk_size: int) -> List[Chunk]:
    """[start, stop) ranges of at most chunk_size consecutive cases covering 0..n."""
    if n < 0:
        raise ValueError(f"n = {n} must be >= 0")
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise ValueError(f"chunk_size = {chunk_size!r} must be a positive integer")
    return [(a, min(a + int(chunk_size), n)) for a in range(0, n, int(chunk_size))]


def _is_dask_client(executor) -> bool:
    return type(executor).__name__ == "Client" and type(executor).__module__.startswith("distributed")


def check_executor(executor) -> None:
    if isinstance(executor, str):
        if executor not in EXECUTORS:
            raise ValueError(f"executor = {executor!r}: expected one of {EXECUTORS}, a dask.distributed.Client "
                             "or a concurrent.futures.Executor")
    elif not (_is_dask_client(executor) or isinstance(executor, cf.Executor)):
        raise ValueError(f"executor: expected one of {EXECUTORS}, a dask.distributed.Client or a "
                         f"concurrent.futures.Executor, got {type(executor).__name__}")


def auto_chunk_size(n: int, executor, workers: int) -> int:
    """Chunks small enough that every worker gets several (for balance and progress) and
    that a chunk's inputs and results stay small (at most 256 cases)."""
    if executor == "serial" or executor == "threads":
        return max(1, min(n, 256))
    return max(1, min(256, math.ceil(n / (4 * workers))))


class Progress:
    """A tqdm bar over the cases on stderr when it is a terminal (``show=None``), or when
    asked (``show=True``); nothing otherwise."""

    def __init__(self, total: int, show: Optional[bool], desc: str):
        self._bar = None
        if show is None:
            show = sys.stderr.isatty()
        if show and total > 0:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=total, desc=desc, unit="case", file=sys.stderr)
        self._done = 0

    def to(self, done: int) -> None:
        if self._bar is not None and done > self._done:
            self._bar.update(done - self._done)
        self._done = max(self._done, done)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _process_pool(workers: int) -> cf.ProcessPoolExecutor:
    methods = multiprocessing.get_all_start_methods()
    # forkserver (or spawn): never fork a process that runs C++ and Python threads.
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def run_chunks(task: Task, spec, n: int, executor="threads", chunk_size: Optional[int] = None,
               threads: Optional[int] = None, workers: Optional[int] = None, progress: Optional[bool] = None,
               desc: str = "cases") -> List[Dict[str, Any]]:
    """Run ``task(spec, start, stop, threads, progress)`` over the chunks of n cases on ``executor``;
    the chunk results in case order. threads: C++ workers of the "threads" executor
    (default one per core); workers: processes of the "processes" executor (default one
    per core)."""
    check_executor(executor)
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers = {workers} must be >= 1")
    if chunk_size is None:
        chunk_size = auto_chunk_size(n, executor, workers)
    parts = chunks(n, chunk_size)
    bar = Progress(n, progress, desc)
    try:
        if executor in ("serial", "threads"):
            return _in_this_process(task, spec, parts, executor, threads, bar)
        if _is_dask_client(executor):
            return _on_dask(task, spec, parts, executor, bar)
        if executor == "processes" or isinstance(executor, cf.ProcessPoolExecutor):
            _check_picklable(spec)
        if executor == "processes":
            with _process_pool(workers) as pool:
                return _on_futures(task, spec, parts, pool, bar)
        return _on_futures(task, spec, parts, executor, bar)
    finally:
        bar.close()


def _in_this_process(task, spec, parts, executor, threads, bar) -> List[Dict[str, Any]]:
    if executor == "serial":
        n_threads = 1
    else:
        n_threads = default_workers() if threads is None else int(threads)
        if n_threads < 1:
            raise ValueError(f"threads = {threads} must be >= 1")
    pool = _core.ThreadPool(n_threads) if n_threads > 1 else 1
    staged = hasattr(task, "prepare") and hasattr(task, "complete")
    if executor == "serial" or not staged:
        out = []
        for start, stop in parts:
            out.append(task(spec, start, stop, pool, progress=lambda done, total, s=start: bar.to(s + done)))
            bar.to(stop)
        return out
    # A pipeline: the next chunk's inputs are drawn here (Python) while the C++ pool runs
    # the current one in a helper thread (the GIL released).
    stop_event = threading.Event()

    def run(prepared, start):
        def progress(done, total):
            bar.to(start + done)
            return not stop_event.is_set()

        return task.complete(spec, prepared, pool, progress)

    out = []
    with cf.ThreadPoolExecutor(max_workers=1) as helper:
        running = None
        try:
            for start, stop in parts:
                prepared = task.prepare(spec, start, stop)
                if running is not None:
                    out.append(running.result())
                running = helper.submit(run, prepared, start)
            if running is not None:
                out.append(running.result())
        except BaseException:
            stop_event.set()  # the C++ batch stops at its next progress report
            raise
    return out


def _check_picklable(spec) -> None:
    try:
        pickle.dumps(spec)
    except Exception as exc:
        raise ValueError(f"worker processes receive the batch by pickle, and it does not pickle: {exc}. Use module-level "
                         "functions (not lambdas) for references or analyses, the built-in manoeuvres, or the "
                         "'threads' executor or Dask (cloudpickle)") from None


def _on_futures(task, spec, parts, pool: cf.Executor, bar) -> List[Dict[str, Any]]:
    futures = {pool.submit(task, spec, start, stop): k for k, (start, stop) in enumerate(parts)}
    out: List[Optional[Dict[str, Any]]] = [None] * len(parts)
    done = 0
    try:
        for fut in cf.as_completed(futures):
            k = futures[fut]
            out[k] = fut.result()
            done += parts[k][1] - parts[k][0]
            bar.to(done)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return out  # type: ignore[return-value]


def _on_dask(task, spec, parts, client, bar) -> List[Dict[str, Any]]:
    from distributed import as_completed

    # hash=False: a content-hashed key would be shared with an earlier call's scatter of the
    # same batch, whose release can then remove the data under this call's tasks ("lost
    # dependencies": dask/distributed#4612, stumpy-dev/stumpy#289).
    remote = client.scatter(spec, broadcast=True, hash=False)
    futures = [client.submit(task, remote, start, stop, pure=False) for start, stop in parts]
    index = {f.key: k for k, f in enumerate(futures)}
    out: List[Optional[Dict[str, Any]]] = [None] * len(parts)
    done = 0
    try:
        for fut in as_completed(futures):
            k = index[fut.key]
            out[k] = fut.result()
            done += parts[k][1] - parts[k][0]
            bar.to(done)
    except BaseException:
        client.cancel(futures)
        raise
    return out  # type: ignore[return-value]


def concatenate(results: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """The chunk results joined along the cases (arrays concatenated, lists extended)."""
    if not results:
        return {}
    out = {}
    for key, first in results[0].items():
        if isinstance(first, np.ndarray):
            out[key] = np.concatenate([r[key] for r in results], axis=0)
        elif isinstance(first, list):
            out[key] = [v for r in results for v in r[key]]
        elif isinstance(first, dict):
            out[key] = concatenate([r[key] for r in results])
        else:
            out[key] = first  # the same in every chunk (e.g. the time axis)
    return out
