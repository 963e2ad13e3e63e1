"""The obstacle run: with an obstacle on the straight path the hand keeps clear of it and still reaches the target.

A grey post stands on the table on the straight line from where the hand starts (the body's initial hand position) to a
target object, a red ball on a grey stand as in ``run_reach`` (experiments/reach.py). Grey has no colour saturation,
so the perceptual field gets no input from the post (brain/perception.py: colour strength = saturation) and the
looking system never selects it. The paper leaves open how obstacles are sensed; here the experiment declares the
post to the brain (its table position and radius, like a known fixture) with ``rig.set_obstacles`` (in process the
brain's ``set_obstacles``, over the bus the brain's ``control/brain/obstacles`` queryable); the arm's heading
dynamics, Eq. (3) (brain/reaching/arm.py), then repel the hand's heading from it.

The brain (mode ``reach``, cued to the target's colour) looks at the target and reaches; every control period the
hand position (``tel.peaks["hand_pos"]``) is recorded until the reach's CoS comes on or a step limit. Clearance at a
point of the path = distance from the hand's centre to the post's centre - post radius - hand radius (R of Eq. (3),
``ArmParams.hand_radius``): negative means the hand overlaps the post. The same run with the post on the table but not
declared, from the same start with the same seed, is the control: its path shows where the straight reach would have
gone (through the post).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from body import Scene, SceneObject
from body.scene import NAMED_COLOURS
from brain.perception import hue_of_rgb
from brain.reaching import ArmParams
from experiments.reach import OBJECT, ReachConfig

POST = "obstacle_post"
POST_COLOUR = "grey"


@dataclass(frozen=True)
class ObstacleConfig:
    """Geometry of the run [m, base_link table plane].

    - ``start``: where the hand starts, the body's initial hand position (``BodyConfig.initial_hand``); only used to
      place the post (the report measures the start from the path).
    - ``target``: the target object's position; its colour, size and stand are ``ReachConfig``'s (a red
      5 cm ball, its centre at the hand's gaze height).
    - ``along``: the post's centre is at this fraction of the straight line from ``start`` to ``target``.
    - ``radius``, ``height``: the post (a cylinder of diameter 2 ``radius``), declared to the brain with ``radius``;
      15 cm high, higher than the hand's tool point (10 cm above the table): the hand would hit
      it.
    - ``max_steps``: control periods (10 ms) per run before it counts as not reached; ``path_every``: the report
      keeps every this many path points (the clearance is measured on all of them).
    """

    start: tuple[float, float] = (0.55, -0.40)
    target: tuple[float, float] = (0.60, 0.15)
    along: float = 0.5
    radius: float = 0.03
    height: float = 0.15
    colour: str = ReachConfig.colour
    size: float = ReachConfig.size
    stand: float = ReachConfig.stand
    max_steps: int = 3000
    path_every: int = 5

    def __post_init__(self) -> None:
        if not 0.0 < self.along < 1.0:
            raise ValueError(f"ObstacleConfig.along must be in (0, 1), got {self.along}")
        if not 0.005 <= self.radius <= 0.15:
            raise ValueError(f"ObstacleConfig.radius must be in [0.005, 0.15] m, got {self.radius}")
        if self.max_steps < 1 or self.path_every < 1:
            raise ValueError("ObstacleConfig.max_steps and path_every must be positive")

    @property
    def obstacle(self) -> tuple[float, float]:
        """The post's centre (x, y) [m]."""
        s, t = np.asarray(self.start, float), np.asarray(self.target, float)
        x, y = s + self.along * (t - s)
        return float(x), float(y)


def clearances(path, centre, radius: float, hand_radius: float) -> np.ndarray:
    """Per path point: distance hand centre -> obstacle centre - obstacle radius - hand radius [m]."""
    p = np.asarray(path, float).reshape(-1, 2)
    return np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1]) - radius - hand_radius


def segment_clearance(a, b, centre, radius: float, hand_radius: float) -> float:
    """The clearance a hand moving on the straight segment a -> b would keep from the obstacle [m]."""
    a, b, c = (np.asarray(v, float) for v in (a, b, centre))
    ab = b - a
    s = 0.0 if not ab.any() else float(np.clip((c - a) @ ab / (ab @ ab), 0.0, 1.0))
    return float(np.hypot(*(a + s * ab - c))) - radius - hand_radius


#: The post's centre must lie at least this much beyond touching the hand (hand radius + post radius) from the
#: hand's start and from the target: closer, the hand starts against the post or cannot stop at the target without
#: touching it, and the run tests nothing (targets 14-18 cm from the start, the post halfway, orbited it for 30 s).
ROOM = 0.03


def scene_objects(cfg: ObstacleConfig) -> tuple[SceneObject, SceneObject]:
    """The post and the target object (a SceneError, a ValueError, naming the one that is off the table: the target
    first, since the post's place follows from it; or the two intersecting, or a post with no room for the hand
    around it: a target too near the hand's start)."""
    target = SceneObject(OBJECT, cfg.colour, "sphere", cfg.size, tuple(map(float, cfg.target)), stand=cfg.stand)
    try:
        post = SceneObject(POST, POST_COLOUR, "cylinder", (2.0 * cfg.radius, cfg.height), cfg.obstacle)
        Scene.of((post, target))
    except ValueError as err:
        raise type(err)(f"the post, halfway from the hand's start to the target: {err}") from None
    R = ArmParams().hand_radius
    need = R + cfg.radius + ROOM
    for what, point in (("the hand's start", cfg.start), ("the target", cfg.target)):
        d = float(np.hypot(*(np.asarray(point, float) - cfg.obstacle)))
        if d < need:
            raise ValueError(
                f"the post would stand {100 * d:.1f} cm from {what} ({100 * need:.0f} cm needed: hand radius "
                f"{100 * R:.0f} + post radius {100 * cfg.radius:.0f} + {100 * ROOM:.0f} cm to pass it); the target "
                f"must lie at least {100 * need / min(cfg.along, 1.0 - cfg.along):.0f} cm from the hand's start "
                f"{tuple(cfg.start)}"
            )
    return post, target


def _place(rig, cfg: ObstacleConfig, declare: bool) -> None:
    """The post and the target object on the table; the post declared to the brain (or no obstacles); reach mode."""
    objects = scene_objects(cfg)
    for obj in objects:
        rig.remove(obj.name)
    for obj in objects:
        rig.add(obj)
    rig.set_obstacles([[*cfg.obstacle, cfg.radius]] if declare else [])
    rig.set_mode("reach", hue_of_rgb(NAMED_COLOURS[cfg.colour]))


def run_path(rig, cfg: ObstacleConfig, declare: bool, progress=None, hand_radius: float | None = None) -> dict:
    """One reach for the target with the post on the table, declared to the brain or not; the hand's whole path."""
    R = ArmParams().hand_radius if hand_radius is None else hand_radius
    t_wall = time.monotonic()
    _place(rig, cfg, declare)
    tel = rig.step()
    reaches = tel.counters.get("org.reaches", 0)
    t0 = tel.time
    path = [tel.peaks["hand_pos"][:2]]
    ok = False
    for k in range(cfg.max_steps):
        tel = rig.step()
        path.append(tel.peaks["hand_pos"][:2])
        if progress and k % 25 == 0:
            progress(k + 1)
        if tel.counters.get("org.reaches", 0) > reaches:
            ok = True
            break
    if progress:
        progress(cfg.max_steps)  # this run is done (the bar counts it full)
    path = np.array(path, float)
    clear = clearances(path, cfg.obstacle, cfg.radius, R)
    k = int(np.argmin(clear))
    hand = path[-1]
    keep = list(range(0, len(path), cfg.path_every))
    if keep[-1] != len(path) - 1:
        keep.append(len(path) - 1)
    return {
        "declared": declare,
        "reached": ok,
        "time_s": tel.time - t0,
        "steps": len(path) - 1,
        "start": path[0].tolist(),
        "hand": hand.tolist(),
        "error_m": float(np.hypot(*(hand - np.asarray(cfg.target, float)))),
        "hand_target_m": list(tel.peaks.get("reach.hand_target_m", (math.nan, math.nan))),
        "min_clearance_m": float(clear[k]),
        "closest_point": path[k].tolist(),
        "path": path[keep].tolist(),
        "wall_s": time.monotonic() - t_wall,
    }


def keeps_clear_and_reaches(summary: dict) -> bool:
    """The issue's check on a run's summary: the hand kept clear of the post (clearance > 0), the reach's CoS came,
    and the hand ended within 5 cm of the target."""
    return bool(summary["min_clearance_m"] > 0.0 and summary["reached"] and summary["error_m"] < 0.05)


def obstacle_report(cfg: ObstacleConfig, declared: dict, control: dict, hand_radius: float | None = None) -> dict:
    """The report of the run with the declared post and of the control run without it."""
    R = ArmParams().hand_radius if hand_radius is None else hand_radius
    line = segment_clearance(declared["start"], cfg.target, cfg.obstacle, cfg.radius, R)
    summary = {
        "min_clearance_m": declared["min_clearance_m"],
        "control_min_clearance_m": control["min_clearance_m"],
        "straight_line_clearance_m": line,
        "straight_line_hits": line < 0.0,
        "control_hits": control["min_clearance_m"] < 0.0,
        "reached": declared["reached"],
        "error_m": declared["error_m"],
        "time_s": declared["time_s"],
        "control_reached": control["reached"],
        "control_error_m": control["error_m"],
        "control_time_s": control["time_s"],
    }
    summary["keeps_clear_and_reaches"] = keeps_clear_and_reaches(summary)
    return {
        "experiment": "obstacle",
        "config": asdict(cfg),
        "obstacle": {
            "x": cfg.obstacle[0],
            "y": cfg.obstacle[1],
            "radius": cfg.radius,
            "height": cfg.height,
            "colour": POST_COLOUR,
        },
        "target": {"x": float(cfg.target[0]), "y": float(cfg.target[1])},
        "hand_radius_m": R,
        "with_obstacle": declared,
        "without_obstacle": control,
        "summary": summary,
    }


def run_obstacle(rig, cfg: ObstacleConfig = ObstacleConfig(), progress=None, control_rig=None) -> dict:
    """The run with the post declared, then the control run without (same start, same noise).

    ``control_rig``: a second rig of the same seed for the control run (over the bus each run gets its own brain and
    body, so that both start from the same state, noise generator included, and run side by side). Without one,
    ``rig`` must be an in-process rig: both runs then start from the body's initial posture and the brain's state at
    the start (noise generator included)."""
    if control_rig is None:
        if not (hasattr(rig, "body") and hasattr(rig, "brain")):
            raise ValueError(
                "run_obstacle: a bus rig needs a control_rig for the run without the obstacle (a bus "
                "reset does not bring back the brain's noise generator)"
            )
        rig.brain.reset()
        state = rig.brain.snapshot()
        rig.obs = rig.body.reset()
        declared = run_path(rig, cfg, True, _offset(progress, 0))
        rig.brain.restore(state)
        rig.obs = rig.body.reset()
        control = run_path(rig, cfg, False, _offset(progress, cfg.max_steps))
    else:
        declared = run_path(rig, cfg, True, _offset(progress, 0))
        control = run_path(control_rig, cfg, False, _offset(progress, cfg.max_steps))
    return obstacle_report(cfg, declared, control)


def _offset(progress, base: int):
    return None if progress is None else (lambda n: progress(base + n))


def figure(report: dict, path):
    """Top view of the table: the hand's path with and without the declared post, the post, the target."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ob, tg, s = report["obstacle"], report["target"], report["summary"]
    R = report["hand_radius_m"]
    fig, ax = plt.subplots(figsize=(7.0, 5.2), layout="constrained")
    ax.add_patch(plt.Circle((ob["y"], ob["x"]), ob["radius"], color="0.45", label="post (declared obstacle)"))
    ax.add_patch(
        plt.Circle(
            (ob["y"], ob["x"]), ob["radius"] + R, fill=False, ls=":", color="0.3", label="hand centre touches the post"
        )
    )
    for key, colour, label in (
        ("with_obstacle", "tab:blue", "post declared"),
        ("without_obstacle", "tab:orange", "not declared (control)"),
    ):
        run = report[key]
        p = np.array(run["path"], float)
        ax.plot(
            p[:, 1],
            p[:, 0],
            color=colour,
            lw=1.8,
            label=f"{label}: clearance {100 * run['min_clearance_m']:.1f} cm, error {100 * run['error_m']:.1f} cm"
            + ("" if run["reached"] else " (not reached)"),
        )
        ax.plot(*run["closest_point"][::-1], "x", color=colour)
    start = report["with_obstacle"]["start"]
    ax.plot(start[1], start[0], "ks", label="hand start")
    ax.plot(tg["y"], tg["x"], "o", color="tab:red", ms=10, label="target object")
    goal = report["with_obstacle"]["hand_target_m"]
    if all(v is not None and math.isfinite(v) for v in goal):
        ax.plot(goal[1], goal[0], "+", color="tab:red", ms=12, label="hand target (the map's read-out)")
    ax.plot([start[1], tg["y"]], [start[0], tg["x"]], "k--", lw=0.7, label="straight line")
    ax.set_xlabel("y [m] (base_link, + to the robot's left)")
    ax.set_ylabel("x [m] (base_link, forward)")
    ax.invert_xaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(
        "obstacle run: "
        + ("hand keeps clear and reaches" if s["keeps_clear_and_reaches"] else "NOT (clear and reached)")
    )
    fig.legend(fontsize=7, loc="outside lower center", ncols=2)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
