"""Process-wide settings for running the brain and the body."""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def limit_threads(n: int = 1) -> None:
    """Run every BLAS library loaded so far, and OpenCV, with ``n`` threads.

    BLAS: see the note in :mod:`lookreach` (``import lookreach`` before numpy already does this through the
    environment; this catches libraries loaded otherwise). OpenCV: the brain's retina shrinks a 320 x 240 frame to
    64 x 48 cells every step, and OpenCV's thread pool made that slower (0.155 ms on 2 threads, 0.100 ms on one, a
    2-core machine); the body's polygon fills are single-threaded anyway.
    """
    import cv2

    threadpool_limits(limits=n, user_api="blas")
    cv2.setNumThreads(n)
