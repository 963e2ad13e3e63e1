"""Learning to reach (paper Sec. IV, Figs. 5-8): look-and-learn over a grid of hand goals, then reach for objects.

``run_learn``: the brain in mode ``learn`` works through its internally generated goals (brain.reaching.goals); each
act moves the hand, looks at it and learns Eq. (2) until saturation. The report has per act the goal, the hand and
the gaze during the learning window, and the onset / offset times of the intention nodes (Fig. 7), plus whether they
came in the paper's order (move hand -> look at hand -> learning window -> next act).

``run_reach``: per target one object is placed there, the brain (mode ``reach``, cued to the object's colour) finds
it, looks, and reaches; the hand position when the reach's CoS comes on is compared with the target in the table
plane. Objects are 5 cm balls on thin grey stands (grey has no colour strength: the brain sees only the ball) whose
centre is at the height where the gaze meets the hand while learning (15.4 cm above the table, sd 0.8 cm, measured
over the 35 acts of the 10 cm grid), which is what the map associates gaze with: the hand's height is constant
(paper Sec. III-C), so a gaze direction names a point of the hand plane; an object seen at another height is reached
short or long by parallax (about 1 cm along x per cm of height). A small object also gives the saccade one place to
land (on a standing 25 cm cylinder it landed anywhere along it, sd 3 cm of height).

``run_sequence``: the objects of a scene stay on the table and the brain chooses among them (Fig. 9); its memory of
the colours already reached (``seq.reached``, brain/reaching/sequencing.py) moves it on to the next object. The
shipped scenes ``three`` and ``arc`` hold balls on stands like ``run_reach``'s, each of its own hue.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from body import SceneObject
from body.scene import NAMED_COLOURS
from brain.perception import hue_of_rgb
from brain.reaching import ReachingParams
from experiments import MAX_REACHES, is_count
from experiments.colours import visible
from experiments.measure import in_view

TRACED = (
    "org.learn",
    "org.move_hand",
    "org.move_head",
    "org.learn_window",
    "org.cos_learn",
    "org.cos_move_hand",
    "org.cos_move_head",
    "org.hand_first",
    "org.learn_done",
    "org.reach",
    "org.cos_reach",
    "org.head_first",
)
OBJECT = "reach_target"
#: Where the gaze meets the hand while learning, above the table [m] (mean over the 35 acts of the 10 cm grid).
HAND_GAZE_HEIGHT = 0.154
OBJECT_DIAMETER = 0.05
#: A learning act fixated its hand if the optical axis met the hand's gaze height within this of the hand [m]: the
#: map learns that gaze as the hand's place, so a fixation this far off teaches it an error as large as the most a
#: reach may miss by (5 cm). A learned gain map fixates within ~1-2 cm; one learned from too few saccades was seen
#: 6 deg (~10 cm) off at a corner node (docs/history.md).
FIXATION_TOLERANCE_M = 0.05


@dataclass(frozen=True)
class LearnConfig:
    max_steps: int = 200_000
    trace_every: int = 1  # record the node activations every this many steps
    # An act not done after this much robot time has stalled: the run stops and says where (an act takes ~3.1-3.6 s;
    # one whose hand the camera cannot see would otherwise wait for it until max_steps, ~33 min of robot time). The
    # same default as ReachingParams.act_stall_s, after which a brain on its own reports the act.
    max_act_s: float = ReachingParams.act_stall_s


def _onsets(trace: list[dict], key: str, t0: float, t1: float) -> tuple[float | None, float | None]:
    """First rise above 0.5 in [t0, t1) and the fall after it."""
    on = off = None
    for row in trace:
        if not t0 <= row["t"] < t1:
            continue
        if on is None and row[key] > 0.5:
            on = row["t"]
        elif on is not None and off is None and row[key] <= 0.5:
            off = row["t"]
    return on, off


def act_phases(trace: list[dict]) -> list[dict]:
    """Split the recorded time course into learning acts (rising edges of org.learn) and time each intention."""
    starts = [
        r["t"] for i, r in enumerate(trace) if r["org.learn"] > 0.5 and (i == 0 or trace[i - 1]["org.learn"] <= 0.5)
    ]
    acts = []
    for k, t0 in enumerate(starts):
        t1 = starts[k + 1] if k + 1 < len(starts) else float("inf")
        ph = {n: _onsets(trace, f"org.{n}", t0, t1) for n in ("move_hand", "move_head", "learn_window", "cos_learn")}
        order = [t0, ph["move_hand"][0], ph["move_head"][0], ph["learn_window"][0], ph["cos_learn"][0]]
        in_order = all(x is not None for x in order) and all(a < b for a, b in zip(order, order[1:], strict=False))
        # the precondition: the head moves only after the hand movement has finished
        hand_first = in_order and ph["move_hand"][1] is not None and ph["move_hand"][1] <= ph["move_head"][0]
        acts.append(
            {
                "start": t0,
                **{f"{n}_on": v[0] for n, v in ph.items()},
                **{f"{n}_off": v[1] for n, v in ph.items()},
                "in_order": bool(in_order and hand_first),
            }
        )
    return acts


def fixation_error_m(kin, window: list[tuple]) -> float | None:
    """Median distance between the hand (x, y) and where the optical axis meets the hand's gaze height
    (HAND_GAZE_HEIGHT) over a learning window's samples (hand (x, y), head (pan, tilt), goal) [m]; None for an
    empty window or a gaze above that plane."""
    d = []
    for hand, head, _ in window:
        gaze = kin.gaze_on_table(np.asarray(head, float), height=HAND_GAZE_HEIGHT)
        d.append(np.inf if gaze is None else float(np.hypot(gaze[0] - hand[0], gaze[1] - hand[1])))
    return float(np.median(d)) if d and np.isfinite(np.median(d)) else None


def fixations(summary: dict) -> str:
    """A learn summary's fixation figures in words (the learn command's last line, the demo's index page)."""
    if summary.get("max_fixation_error_m") is None:
        return "no fixation measured"
    return (
        f"the gaze {100 * summary['mean_fixation_error_m']:.1f} cm from the hand on average, at most "
        f"{100 * summary['max_fixation_error_m']:.1f} cm, {summary['acts_fixated']} within "
        f"{100 * summary['fixation_tolerance_m']:.0f} cm"
    )


def run_learn(rig, cfg: LearnConfig = LearnConfig(), progress=None) -> dict:
    """Look-and-learn over the brain's goals until none are left, or until an act has not ended after
    ``cfg.max_act_s`` (the summary's ``stalled`` then says where it stood, see :func:`stall_report`)."""
    kin = rig.kinematics
    rig.set_mode("learn")
    trace: list[dict] = []
    acts: list[dict] = []
    done = 0
    window: list[tuple] = []
    tel = rig.step()
    total = tel.counters.get("org.goals_left", 0)
    start = {"head": list(tel.peaks["head_q"]), "hand": list(tel.peaks["hand_pos"][:2])}
    t_wall = time.monotonic()
    t_act = tel.time
    stalled = None
    for step in range(cfg.max_steps):
        tel = rig.step()
        if step % cfg.trace_every == 0:
            trace.append({"t": tel.time, **{k: tel.nodes.get(k, 0.0) for k in TRACED}})
        if tel.nodes.get("org.learn_window", 0.0) > 0.5 and tel.nodes.get("org.cos_learn", 0.0) <= 0.5:
            window.append((tel.peaks["hand_pos"][:2], tel.peaks["head_q"], tel.peaks.get("reach.goal_m")))
        n = tel.counters.get("org.learning_acts", 0)
        if n > done:
            done = n
            hand, head, goal = window[-1] if window else ((np.nan,) * 2, (np.nan,) * 2, (np.nan,) * 2)
            acts.append(
                {
                    "index": n - 1,
                    "time": tel.time,
                    "goal": list(goal),
                    "hand": list(hand),
                    "gaze_rad": list(head),
                    "window_steps": len(window),
                    "fixation_error_m": fixation_error_m(kin, window),
                }
            )
            window = []
            t_act = tel.time
            if progress:
                progress(done)
        if tel.counters.get("org.goals_left", 1) == 0 and done >= total:
            break
        if tel.time - t_act > cfg.max_act_s:
            stalled = stall_report(kin, tel, done, cfg.max_act_s)
            break
    phases = act_phases(trace)
    for a, ph in zip(acts, phases, strict=False):
        a["phases"] = ph
    fix = [a["fixation_error_m"] for a in acts if a["fixation_error_m"] is not None]
    return {
        "experiment": "learn",
        "config": asdict(cfg),
        "start": start,
        "acts": acts,
        "trace": trace[:: max(1, len(trace) // 4000)],
        "summary": {
            "n": len(acts),
            "acts_in_order": int(sum(p["in_order"] for p in phases[: len(acts)])),
            "acts_fixated": sum(e <= FIXATION_TOLERANCE_M for e in fix),
            "fixation_tolerance_m": FIXATION_TOLERANCE_M,
            "mean_fixation_error_m": float(np.mean(fix)) if fix else None,
            "max_fixation_error_m": max(fix) if fix else None,
            "sim_time_s": tel.time,
            "wall_time_s": time.monotonic() - t_wall,
            "stalled": stalled,
        },
    }


def stall_report(kin, tel, act: int, after_s: float) -> dict:
    """Where a stalled learning act stands: its goal, the hand, the gaze, whether the camera sees the hand, and the
    intention and CoS nodes that are on."""
    hand, head = list(tel.peaks["hand_pos"][:2]), list(tel.peaks["head_q"])
    goal = tel.peaks.get("reach.goal_m")
    return {
        "act": act,
        "after_s": after_s,
        "time": tel.time,
        "goal": None if goal is None else list(goal),
        "hand": hand,
        "gaze_rad": head,
        "hand_in_view": in_view(kin, head, (*hand, HAND_GAZE_HEIGHT)),
        "nodes_on": [k for k in TRACED if tel.nodes.get(k, 0.0) > 0.5],
    }


def stall_text(stalled: dict) -> str:
    """A stalled act in words (the learn command's error)."""
    where = "in view" if stalled["hand_in_view"] else "out of the camera's view"
    on = ", ".join(stalled["nodes_on"]) or "none"
    return (
        f"learning act {stalled['act'] + 1} stalled: not done after {stalled['after_s']:g} s of robot time "
        f"(hand at ({stalled['hand'][0]:.3f}, {stalled['hand'][1]:.3f}) m, {where}; gaze (pan, tilt) "
        f"({stalled['gaze_rad'][0]:.3f}, {stalled['gaze_rad'][1]:.3f}) rad; on: {on})"
    )


#: The most targets one reach run takes. A reach takes ~2-5 s of robot time and may take up to
#: ``max_steps_per_target`` periods (30 s): 10,000 is a day of robot time at the worst; a longer list is a mistake
#: (a generated file gone wrong), refused before anything runs rather than found hours in.
MAX_TARGETS = 10_000


@dataclass(frozen=True)
class ReachConfig:
    targets: tuple[tuple[float, float], ...] = ((0.6, 0.0),)
    colour: str = "red"
    size: float = OBJECT_DIAMETER  # ball diameter [m] (see the module docstring)
    stand: float = HAND_GAZE_HEIGHT - 0.5 * OBJECT_DIAMETER  # the ball's centre at the hand's gaze height
    max_steps_per_target: int = 3000
    restart: bool = True  # body and brain state (not the maps) back to the start before each target (rig.reset())

    def __post_init__(self) -> None:
        if not 1 <= len(self.targets) <= MAX_TARGETS:
            raise ValueError(f"{len(self.targets)} targets; a run takes 1 to {MAX_TARGETS:,}")
        # Every target can be placed, checked here so that a bad one costs no run: ValueError naming the first.
        for i, (x, y) in enumerate(self.targets):
            try:
                target_object(self, x, y)
            except ValueError as err:
                raise ValueError(f"target {i} ({x}, {y}): {err}") from None


def target_object(cfg: ReachConfig, x: float, y: float) -> SceneObject:
    """The object placed for the target (x, y); a position off the table raises SceneError (a ValueError)."""
    return SceneObject(OBJECT, cfg.colour, "sphere", cfg.size, (float(x), float(y)), stand=cfg.stand)


def run_reach(rig, cfg: ReachConfig, progress=None) -> dict:
    """Reach for one object at each target in turn, each from the initial posture (``cfg.restart``)."""
    kin = rig.kinematics
    rig.set_mode("reach", hue_of_rgb(NAMED_COLOURS[cfg.colour]))
    results = []
    reaches = None
    for i, (x, y) in enumerate(cfg.targets):
        if i and cfg.restart:
            # Every reach starts from the initial posture, in process and over the bus (control/body/reset and
            # control/brain/reset): otherwise the hand starts where the last reach ended, and an object next to it,
            # under or behind the hand, is never selected. The reach count is read again after the reset.
            rig.reset()
            reaches = None
        rig.remove(OBJECT)  # the last target's, or one a run before left on this rig (a no-op when absent)
        rig.add(target_object(cfg, x, y))
        tel = rig.step()
        if reaches is None:
            reaches = tel.counters.get("org.reaches", 0)
        t0 = tel.time
        ok = False
        for _ in range(cfg.max_steps_per_target):
            tel = rig.step()
            if tel.counters.get("org.reaches", 0) > reaches:
                reaches = tel.counters["org.reaches"]
                ok = True
                break
        hand = np.array(tel.peaks["hand_pos"][:2])
        gaze = kin.gaze_on_table(np.array(tel.peaks["head_q"]))
        results.append(
            {
                "index": i,
                "target": {"x": float(x), "y": float(y)},
                "reached": ok,
                "hand": hand.tolist(),
                "error_m": float(np.hypot(*(hand - (x, y)))),
                "gaze_on_table": None if gaze is None else [float(gaze[0]), float(gaze[1])],
                "gaze_rad": [float(v) for v in tel.peaks["head_q"]],
                "hand_target_m": list(tel.peaks.get("reach.hand_target_m", (np.nan, np.nan))),
                "time_s": tel.time - t0,
            }
        )
        if progress:
            progress(i + 1)
    err = np.array([r["error_m"] for r in results if r["reached"]])
    summary = {
        "n": len(results),
        "reached": int(err.size),
        "mean_error_m": float(err.mean()) if err.size else None,
        "max_error_m": float(err.max()) if err.size else None,
    }
    return {"experiment": "reach", "config": asdict(cfg), "targets": results, "summary": summary}


#: An object's centre further than this from HAND_GAZE_HEIGHT gets a parallax warning before a sequence [m].
PARALLAX_TOLERANCE = 0.03


def stand_to(obj, height: float = HAND_GAZE_HEIGHT) -> float:
    """The stand that puts ``obj``'s centre at ``height`` (0 for an object whose centre is already above it) [m]."""
    return max(0.0, height - 0.5 * obj.own_height)


def parallax_warnings(objects, height: float = HAND_GAZE_HEIGHT, tolerance: float = PARALLAX_TOLERANCE) -> list[str]:
    """One message per visible object whose centre lies more than ``tolerance`` above or below ``height``, where
    the map relates gaze to the hand: the brain reaches where its gaze line meets that height (the module docstring),
    so such an object is reached short or long by up to ~1 cm per cm of the difference (balls lying on the table top,
    13 cm below it: 9.6-13.2 cm off in a sequence). Grey, white and black objects are never targets: no message."""
    out = []
    for obj in (o for o in objects if visible(o.colour)):
        dz = obj.centre[2] - height
        if abs(dz) > tolerance:
            where = "below" if dz < 0 else "above"
            out.append(
                f"object {obj.name!r}: its centre is {100 * abs(dz):.1f} cm {where} the height the maps relate gaze "
                f"to the hand at ({100 * height:.1f} cm above the table): expect it to be reached up to about "
                f"{100 * abs(dz):.0f} cm short or long (a stand of {stand_to(obj, height):.3f} m puts its centre "
                "there)"
            )
    return out


def on_stands(objects, height: float = HAND_GAZE_HEIGHT, tolerance: float = PARALLAX_TOLERANCE):
    """The objects as a sequence presents them by default: each visible object lying on the table top (no stand)
    whose centre is more than ``tolerance`` below ``height`` is put on a grey stand that brings its centre there, as
    ``lookreach reach`` places its targets, since the maps relate gaze to the hand at that height (see
    :func:`parallax_warnings`). Objects on stands, grey / white / black ones and tall ones are kept as they are.
    Returns the objects and one line per object raised."""
    out, notes = [], []
    for obj in objects:
        if visible(obj.colour) and obj.stand == 0.0 and obj.centre[2] < height - tolerance:
            obj = replace(obj, stand=round(stand_to(obj, height), 4))
            notes.append(
                f"object {obj.name!r} put on a stand of {obj.stand:.3f} m (its centre at {100 * height:.1f} cm)"
            )
        out.append(obj)
    return out, notes


@dataclass(frozen=True)
class SequenceConfig:
    reaches: int = 9
    # No reach for this long (60 s of robot time; one takes 3-10 s, the hand's way home and the search included): the
    # sequence stops and says so. The run's length scales with the reaches asked for, not with a fixed limit.
    max_steps_per_reach: int = 6000
    max_steps: int | None = None  # a limit on the whole run [periods] on top (None: none)

    def __post_init__(self) -> None:
        if not (is_count(self.reaches) and self.reaches <= MAX_REACHES):
            raise ValueError(f"{self.reaches!r} reaches; a sequence takes 1 to {MAX_REACHES:,}")
        if not is_count(self.max_steps_per_reach) or not (self.max_steps is None or is_count(self.max_steps)):
            raise ValueError("SequenceConfig.max_steps_per_reach and max_steps must be positive integers")


def run_sequence(rig, objects, cfg: SequenceConfig = SequenceConfig(), progress=None) -> dict:
    """Autonomous sequence (the paper's Fig. 9): the objects stay on the table, the brain in mode ``reach`` with no
    colour cue picks one after the other (the memory of the colours already reached, ``seq.reached``, keeps it from
    picking one again before all were reached), looks and reaches; per reach the hand is compared with the nearest
    object. After each reach the hand returns to where it was when the sequence began
    (``SequencingParams.home_hand``), so start from the initial posture (a fresh or reset rig), where the arm hides
    none of the objects."""
    kin = rig.kinematics
    for obj in objects:
        rig.add(obj)
    rig.set_mode("reach", None)
    positions = np.array([o.position[:2] for o in objects], float)
    results = []
    reaches = None
    tel = rig.step()
    start = t0 = tel.time
    step = last_reach = 0
    stalled = False
    while cfg.max_steps is None or step < cfg.max_steps:
        if step - last_reach >= cfg.max_steps_per_reach:
            stalled = True
            break
        step += 1
        tel = rig.step()
        n = tel.counters.get("org.reaches", 0)
        if reaches is None:
            reaches = n
        if n > reaches:
            reaches = n
            hand = np.array(tel.peaks["hand_pos"][:2])
            d = np.hypot(*(positions - hand).T)
            k = int(np.argmin(d))
            gaze = kin.gaze_on_table(np.array(tel.peaks["head_q"]))
            results.append(
                {
                    "index": len(results),
                    "time_s": tel.time - t0,
                    "hand": hand.tolist(),
                    "nearest": objects[k].name,
                    "error_m": float(d[k]),
                    "gaze_on_table": None if gaze is None else [float(gaze[0]), float(gaze[1])],
                }
            )
            t0 = tel.time
            last_reach = step
            if progress:
                progress(len(results))
            if len(results) >= cfg.reaches:
                break
    err = np.array([r["error_m"] for r in results])
    counts = {o.name: sum(r["nearest"] == o.name for r in results) for o in objects}
    stopped = None
    if len(results) < cfg.reaches:  # a limit came first: say so, the report alone would look complete
        ran = tel.time - start
        if stalled:
            stopped = (
                f"{len(results)} of {cfg.reaches} reaches: none in the last {cfg.max_steps_per_reach} steps "
                f"({ran:.0f} s of robot time in all; the limit is max_steps_per_reach)"
            )
        else:
            limit = f"the sequence's limit of {cfg.max_steps} steps ({ran:.0f} s of robot time)"
            stopped = (
                f"{len(results)} of {cfg.reaches} reaches in {limit}; none in its last {tel.time - t0:.0f} s"
                if results
                else f"no reach in {limit}"
            )
    return {
        "experiment": "sequence",
        "config": asdict(cfg),
        "reaches": results,
        "summary": {
            "n": len(results),
            "per_object": counts,
            "never_nearest": [name for name, c in counts.items() if c == 0],
            "stopped": stopped,
            "mean_error_m": float(err.mean()) if err.size else None,
            "max_error_m": float(err.max()) if err.size else None,
        },
    }
