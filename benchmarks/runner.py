"""Collects the figures of every benchmark module in this package."""

from __future__ import annotations

import importlib
import pkgutil

import benchmarks

HELPERS = {"runner", "timing", "cli"}


def area_modules() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(benchmarks.__path__) if m.name not in HELPERS)


def check_only(only: str | None) -> None:
    """ValueError if ``only`` (a prefix of area names) names no benchmark area."""
    if only is not None and not (only and any(area.startswith(only) for area in area_modules())):
        raise ValueError(f"no benchmark area starts with {only!r} (areas: {', '.join(area_modules())})")


def run_all(quick: bool = False, only: str | None = None) -> dict:
    """``{"figures": {name: {...}}}`` for every area (or the areas whose name starts with ``only``)."""
    check_only(only)
    figures: dict = {}
    for area in area_modules():
        if only and not area.startswith(only):
            continue
        module = importlib.import_module(f"benchmarks.{area}")
        for name, fig in module.run(quick=quick).items():
            figures[name] = fig.as_dict()
    return {"figures": figures}
