"""Whole-loop figures: how fast the robot runs, not one component.

* ``loop.realtime_factor``: simulated seconds per wall second of the lockstep bus loop with everything in it - the
  body process (multibody, software camera, scene ``three``), the brain process (``brain.controller.Brain`` at its
  default configuration, mode ``learn``: looking, organisation, gaze / hand / hand-target fields, the arm and the 4-D
  map's read-out) and this process reading the telemetry (``experiments.rig.BusRig``, as every experiment does). The
  loop is timed in chunks of ``CHUNK`` control periods (1 s of robot time each) from the arrival of the telemetry;
  the figure is the median over the chunks. Higher is better (``"better": "higher"``). Baseline, same run: the same
  brain, body and scene stepped alternately in one process (``InProcessRig``), no bus.
* ``demo.wall``: the wall time of the whole ``lookreach demo``. The demo takes minutes, too long to run inside
  ``lookreach bench``, so the demo times itself and writes ``results/demo_timing.json`` (total and per stage, date,
  load average, whether the gain map was reused); the figure reports that file with its path and date (``source``),
  and is left out when there is none. ``LOOKREACH_DEMO_TIMING`` names another file.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks.timing import Figure

CHUNK = 100  # control periods per timed chunk (10 ms each: 1 s of robot time)
WARMUP = 100
DEMO_TIMING = Path(__file__).resolve().parent.parent / "results" / "demo_timing.json"


@dataclass(frozen=True)
class RateFigure(Figure):
    """A figure where higher is better: the target is a minimum, the speed-up is median / baseline."""

    def as_dict(self) -> dict:
        out = super().as_dict()
        out["better"] = "higher"
        if self.baseline is not None and self.baseline_median is not None:
            out["speedup_vs_baseline"] = self.median / self.baseline_median
        return out


@dataclass(frozen=True)
class ReportedFigure(Figure):
    """A figure read from a file another command wrote (``source``: path, date, notes)."""

    source: dict | None = None

    def as_dict(self) -> dict:
        out = super().as_dict()
        if self.source is not None:
            out["source"] = self.source
        return out


def _rig_factors(rig, chunks: int) -> np.ndarray:
    """Simulated / wall seconds of ``chunks`` chunks of the rig's loop (after a warm-up), scene ``three``, learn."""
    from body import load_scene

    with rig:
        for obj in load_scene("three").objects:
            rig.add(obj)
        rig.set_mode("learn")
        for _ in range(WARMUP):
            rig.step()
        out = np.empty(chunks)
        clock = time.perf_counter
        tel = rig.step()
        for i in range(chunks):
            t_sim, t0 = tel.time, clock()
            for _ in range(CHUNK):
                tel = rig.step()
            out[i] = (tel.time - t_sim) / (clock() - t0)
    return out


def realtime_factor(chunks: int, baseline_chunks: int) -> RateFigure:
    from brain.controller import Brain, BrainConfig
    from experiments.rig import BusRig, InProcessRig

    bus = _rig_factors(BusRig(seed=0), chunks)
    local = _rig_factors(InProcessRig(Brain(BrainConfig(seed=0))), baseline_chunks)
    return RateFigure(
        median=float(np.median(bus)),
        unit="sim s / wall s",
        n=chunks,
        target=5.0,
        baseline="same brain and body in one process, no bus",
        baseline_median=float(np.median(local)),
    )


def demo_wall(path: Path | None = None) -> ReportedFigure | None:
    path = Path(os.environ.get("LOOKREACH_DEMO_TIMING", path or DEMO_TIMING))
    try:
        doc = json.loads(path.read_text())
        wall = float(doc["wall_s"])
    except (OSError, ValueError, KeyError, TypeError):
        print(f"bench: no demo timing at {path} (run 'lookreach demo' first); demo.wall left out", file=sys.stderr)
        return None
    source = {"file": str(path), "date": doc.get("date"), "measured_by": "lookreach demo (it times itself)"}
    for key in ("load_average_start", "load_average_end", "cpus", "gains_reused", "jobs", "rig", "stages_s"):
        if key in doc:
            source[key] = doc[key]
    return ReportedFigure(median=wall, unit="s", n=1, target=180.0, source=source)


def run(quick: bool = False) -> dict[str, Figure]:
    figures: dict[str, Figure] = {"loop.realtime_factor": realtime_factor(5 if quick else 20, 3 if quick else 10)}
    wall = demo_wall()
    if wall is not None:
        figures["demo.wall"] = wall
    return figures
