"""Back end of ``lookreach bench``: machine-readable speed figures, each with a baseline measured in the same run.

Every module ``benchmarks/<area>.py`` (other than this package's helpers) exposes ``run(quick: bool) -> dict`` mapping
figure names to :class:`benchmarks.timing.Figure`; :func:`benchmarks.runner.run_all` collects them.
"""
