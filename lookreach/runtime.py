"""Process-wide settings for running the brain and the body."""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def limit_blas_threads(n: int = 1) -> None:
    """Run every BLAS library loaded so far with ``n`` threads (see the note in :mod:`lookreach`; ``import
    lookreach`` before numpy already does this through the environment, this catches libraries loaded otherwise)."""
    threadpool_limits(limits=n, user_api="blas")
