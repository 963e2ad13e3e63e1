"""Process-wide settings for running the brain and the body."""

from __future__ import annotations

from threadpoolctl import threadpool_limits

_limited = None


def limit_blas_threads(n: int = 1) -> None:
    """Run BLAS with ``n`` threads. The brain's matrix products are small (fields of a few thousand cells): worker
    threads only add hand-over costs, and on a loaded 2-core machine they contend with the other process (measured
    here: a looking step took 9.2 ms with OpenBLAS' default threads beside a busy process, 1.7 ms with one)."""
    global _limited
    if _limited is None:
        _limited = threadpool_limits(limits=n, user_api="blas")
