"""Many runs at once: the C++ batch runner from Python in one call (:mod:`.runner`), and
the executors that spread chunks of a batch over threads, processes or a Dask cluster
(:mod:`.executors`). The public front ends are :mod:`simmodheli.montecarlo` and
:mod:`simmodheli.sweep`; see docs/batch.md."""
from .._core import ThreadPool
from .executors import EXECUTORS, chunks, default_workers, run_chunks
from .runner import ClosedLoopBatch, TrimBatch, closed_loop, simulate, trim

__all__ = ["EXECUTORS", "ClosedLoopBatch", "ThreadPool", "TrimBatch", "chunks", "closed_loop", "default_workers",
           "run_chunks", "simulate", "trim"]
