"""Learning to look (paper Fig. 2, refs [9]-[11]): saccade gain adaptation from naive gains.

The experiment places one object of the chosen colour at a random position on the table; the brain, looking for that
colour, selects it, saccades, measures its own post-saccadic error and adapts its gain map. After each saccade cycle
(end of fixation) the object moves to a new random position. Per saccade the report gives the target, the
post-saccadic error (the angle between optical axis and object, and the object's distance from the image centre in
pixels, measured with the robot's model) and the predicted vs the reached gaze.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass

import numpy as np

from body import SceneObject
from body.overlap import first_overlap
from body.scene import MAX_OBJECTS, NAMED_COLOURS
from brain.perception import hue_of_rgb
from experiments import LEARN_LOOK_SACCADES, MAX_SACCADES, is_count
from experiments.measure import gaze_difference_deg, gaze_error_deg, pixel_error

WORKSPACE = ((0.40, 0.80), (-0.30, 0.30))
OBJECT = "target"


@dataclass(frozen=True)
class LearnLookConfig:
    saccades: int = LEARN_LOOK_SACCADES
    seed: int = 0
    colour: str = "red"
    size: float = 0.05  # sphere diameter [m]
    workspace: tuple[tuple[float, float], tuple[float, float]] = WORKSPACE
    replace_after_steps: int = 300  # no saccade for this long (object in the fovea or out of view): move it
    # No saccade cycle completed for this long (30 s of robot time, ten placements; a cycle takes ~1.4 s): the run
    # stops and says so. The run's length scales with the saccades asked for, not with a fixed limit.
    max_steps_per_saccade: int = 3000
    max_steps: int | None = None  # a limit on the whole run [periods] on top (None: none)

    def __post_init__(self) -> None:
        if not (is_count(self.saccades) and self.saccades <= MAX_SACCADES):
            raise ValueError(f"{self.saccades!r} saccades; a learn-look run takes 1 to {MAX_SACCADES:,}")
        if not is_count(self.max_steps_per_saccade) or not (self.max_steps is None or is_count(self.max_steps)):
            raise ValueError("LearnLookConfig.max_steps_per_saccade and max_steps must be positive integers")


#: Positions drawn for one placement before the workspace counts as too full of distractors.
MAX_PLACEMENT_TRIES = 1000


def free_position(rng: np.random.Generator, cfg: LearnLookConfig, distractors=()) -> SceneObject:
    """The object at a random position of the workspace clear of ``distractors`` (ValueError if none is found in
    MAX_PLACEMENT_TRIES draws, if a distractor has the object's name, or if the table is full)."""
    if any(d.name == OBJECT for d in distractors):
        raise ValueError(f"the name {OBJECT!r} is learn-look's own object; give the scene's object another name")
    if len(distractors) >= MAX_OBJECTS:
        raise ValueError(f"{len(distractors)} objects leave no room for learn-look's ball (at most {MAX_OBJECTS})")
    (x0, x1), (y0, y1) = cfg.workspace
    for _ in range(MAX_PLACEMENT_TRIES):
        obj = SceneObject(
            OBJECT, cfg.colour, "sphere", cfg.size, (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        )
        if first_overlap(obj, distractors) is None:
            return obj
    raise ValueError(f"no place in the workspace clear of the scene's {len(distractors)} objects")


def _place(rig, rng: np.random.Generator, cfg: LearnLookConfig, distractors=(), first: bool = False) -> np.ndarray:
    """Put the object at a random position of the workspace clear of ``distractors`` (they stay on the table)."""
    obj = free_position(rng, cfg, distractors)
    if not first:
        rig.remove(OBJECT)
    rig.add(obj)
    return np.array([*obj.position, cfg.size / 2])


def run_learn_look(rig, cfg: LearnLookConfig, progress=None, distractors=()) -> dict:
    """Run the experiment on ``rig`` (see :mod:`experiments.rig`); returns the report. ``distractors``: the scene
    objects on the rig's table, which the object is placed clear of."""
    rng = np.random.default_rng(cfg.seed)
    kin = rig.kinematics
    rig.set_mode("look", hue_of_rgb(NAMED_COLOURS[cfg.colour]) if cfg.colour in NAMED_COLOURS else None)
    target = _place(rig, rng, cfg, distractors, first=True)
    records: list[dict] = []
    trace: list[dict] = []  # node activations and head angles around the first saccades (for the figure)
    saccades = fixations = 0
    last_event = last_record = 0
    pending: dict | None = None
    tel = None
    start = None
    stalled = False
    for step in itertools.count():
        if cfg.max_steps is not None and step >= cfg.max_steps:
            break
        if step - last_record >= cfg.max_steps_per_saccade:
            stalled = True
            break
        tel = rig.step()
        start = tel.time if start is None else start
        head_q = np.array(tel.peaks["head_q"])
        if len(trace) < 600:
            trace.append(
                {
                    "t": tel.time,
                    "head_q": head_q.tolist(),
                    **{k: v for k, v in tel.nodes.items() if k.startswith("look.")},
                }
            )
        n_sacc, n_fix = tel.counters.get("look.saccades", 0), tel.counters.get("look.fixations", 0)
        if n_sacc > saccades:
            saccades = n_sacc
            pending = {
                "index": len(records),
                "time": tel.time,
                "target": {"x": float(target[0]), "y": float(target[1])},
                "error_deg": gaze_error_deg(kin, head_q, target),
                "error_px": pixel_error(kin, head_q, target),
                "gain": list(tel.peaks.get("look.gain", (np.nan, np.nan))),
            }
            last_event = step
        if n_fix > fixations:
            fixations = n_fix
            if pending is not None:
                predicted = tel.peaks.get("look.predicted_gaze_rad", (np.nan, np.nan))
                pending["predicted_gaze_rad"] = list(predicted)
                pending["reached_gaze_rad"] = head_q.tolist()
                pending["prediction_error_deg"] = gaze_difference_deg(predicted, head_q)
                records.append(pending)
                pending = None
                last_record = step + 1  # steps done when the cycle was recorded
                if progress:
                    progress(len(records))
                if len(records) >= cfg.saccades:
                    break
            target = _place(rig, rng, cfg, distractors)
            last_event = step
        elif step - last_event > cfg.replace_after_steps:
            target = _place(rig, rng, cfg, distractors)
            last_event = step
    summary = summarise(records)
    # A limit came first: say so (the report alone would look complete), and callers keep the gain map of so short a
    # run out of the maps they write.
    summary["stopped"] = None
    if len(records) < cfg.saccades:
        ran = 0.0 if tel is None else tel.time - start
        summary["stopped"] = (
            f"{len(records)} of {cfg.saccades} saccades: none completed in the last {cfg.max_steps_per_saccade} "
            f"steps ({ran:.0f} s of robot time in all; the limit is max_steps_per_saccade)"
            if stalled
            else f"{len(records)} of {cfg.saccades} saccades in the limit of {cfg.max_steps} steps "
            f"({ran:.0f} s of robot time)"
        )
    return {
        "experiment": "learn-look",
        "config": asdict(cfg),
        "saccades": records,
        "trace": trace,
        "summary": summary,
    }


def summarise(records: list[dict], window: int = 20) -> dict:
    err = np.array([r["error_deg"] for r in records])
    pred = np.array([r["prediction_error_deg"] for r in records])
    if err.size == 0:
        return {"n": 0}
    w = min(window, err.size)
    return {
        "n": int(err.size),
        "initial_median_error_deg": float(np.median(err[:w])),
        "final_median_error_deg": float(np.median(err[-w:])),
        "final_median_error_px": float(np.median([r["error_px"] for r in records[-w:]])),
        "median_prediction_error_deg": float(np.nanmedian(pred[-w:])),
        "window": w,
    }
