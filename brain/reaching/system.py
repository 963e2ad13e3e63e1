"""Reaching at run time: what flows into and out of the reaching fields and organisation nodes between two steps.

Before a step (rate-to-space and sensor signals):

- head_q -> Gaussian input of ``reach.gaze``; obs.hand_pos[:2] -> Gaussian input of ``reach.hand``;
- while learning, the current internally generated goal -> ``reach.goal`` (the hand target's input);
- ``org.fovea``: the cued colour at the image centre (perceptual output in a small foveal window, weighted by the
  colour cue), the evidence that a gaze shift landed on the cued thing;
- ``org.hand_at_target`` from the arm; ``org.learn_saturated``: Eq. (2) has converged in the learning window,
  i.e. max |P (P - W)| = |dW/dt| tau_l / c_learn is below ``ReachingParams.saturation``;
- the task inputs ``org.reach_task`` / ``org.learn_task``.

After a step (space-to-rate): the hand target is the centroid of ``reach.hand_target``'s activation over its
supra-threshold region (``ReachingParams.target_readout_level``; in metres); the arm's
heading dynamics (:mod:`brain.reaching.arm`) turn it into the hand velocity, scaled by the "move hand" intention; the
"move head" intention becomes the looking system's ``look_task``. Rising edges of ``org.cos_learn`` count learning
acts and advance the goal list; rising edges of ``org.cos_reach`` count reaches.
"""

from __future__ import annotations

import math

import numpy as np

from brain.dnf import Simulator
from brain.looking.architecture import LookingParams
from brain.rate_code import Axis, activation_centroid, centroid
from brain.reaching.architecture import ReachingParams, gaze_axes
from brain.reaching.arm import HeadingDynamics, Obstacle
from brain.reaching.organisation import NODES, name
from lookreach import jsondoc


def noise_generator(seed: int | None, stream: int) -> np.random.Generator:
    """A generator of its own for an element outside the simulator (the arm's heading noise), from the brain's seed
    and a stream number, so that the fields' noise is the same with or without it."""
    return np.random.Generator(np.random.PCG64(None if seed is None else [seed, stream]))


def _cells(axes: tuple[Axis, Axis], xy) -> tuple[float, float]:
    return axes[0].to_cell(float(xy[0])), axes[1].to_cell(float(xy[1]))


def _values(axes: tuple[Axis, Axis], cells: np.ndarray) -> np.ndarray:
    return np.array([axes[0].to_value(cells[0]), axes[1].to_value(cells[1])])


class ReachingSystem:
    def __init__(self, sim: Simulator, params: ReachingParams | None = None, looking: LookingParams | None = None):
        params = params or ReachingParams()
        looking = looking or LookingParams()
        self.sim = sim
        self.p = params
        self.gaze_axes = gaze_axes(params)
        self.hand_axes = (params.hand_x, params.hand_y)
        X, Y, _ = looking.retina.shape
        cx, cy = X // 2, Y // 2
        f = params.fovea_half
        self._fovea = (slice(cx - f, cx + f), slice(cy - f, cy + f))
        self.arm = HeadingDynamics(params.arm, rng=noise_generator(sim.seed, 1))
        self._target_sigmoid = sim.network.elements["reach.hand_target"].sigmoid
        try:
            self._target_sigmoid.inverse(params.target_readout_level)
        except ValueError as err:
            raise ValueError(f"ReachingParams.target_readout_level: {err}") from None
        self.obstacles: list[Obstacle] = []
        self.goals: list[tuple[float, float]] = []
        self.goal_index = 0
        self.task: str | None = None
        self.hand_target = np.full(2, np.nan)
        self.gaze = np.full(2, np.nan)
        self.hand = np.full(2, np.nan)
        self.learning_acts = 0
        self.reaches = 0
        self.act_steps = 0  # steps into the current learning act
        if not (jsondoc.is_finite_number(params.act_stall_s) and params.act_stall_s > 0):
            raise ValueError(f"ReachingParams.act_stall_s must be a positive time [s], got {params.act_stall_s!r}")
        self._edges = {"cos_learn": False, "cos_reach": False}

    # -- configuration ---------------------------------------------------------------------------------------------

    def set_task(self, task: str | None) -> None:
        """``"reach"``, ``"learn"`` or None: which network of Fig. 4 its task input switches on."""
        if task not in (None, "reach", "learn"):
            raise ValueError(f"unknown reaching task {task!r}")
        if task != self.task:  # the same task again (a mode re-sent) goes on with its act and its time
            self.act_steps = 0
        self.task = task
        self._write_tasks()

    def set_goals(self, goals) -> None:
        """The internally generated proprioceptive goals [m], visited in order by the learning acts. All are checked
        before any is set: each a pair of finite numbers inside the hand field (a goal outside it has no blob to
        learn), at least one; else ValueError, and the goals stay as they were."""
        try:
            new = [(x, y) for x, y in goals]
        except (TypeError, ValueError):
            raise ValueError(f"goals: expected a list of (x, y) pairs [m], got {jsondoc.shorten(goals)}") from None
        if not new:
            raise ValueError("goals: no goals")
        (x_ax, y_ax) = self.hand_axes
        for i, (x, y) in enumerate(new):
            if not (jsondoc.is_finite_number(x) and jsondoc.is_finite_number(y)):
                raise ValueError(f"goals[{i}]: expected two finite numbers [m], got {jsondoc.shorten((x, y))}")
            if not (x_ax.low <= x <= x_ax.high and y_ax.low <= y <= y_ax.high):
                raise ValueError(
                    f"goals[{i}]: ({x:g}, {y:g}) m lies outside the hand field "
                    f"(x {x_ax.low:g}..{x_ax.high:g}, y {y_ax.low:g}..{y_ax.high:g} m)"
                )
        self.goals = [(float(x), float(y)) for x, y in new]
        self.goal_index = 0
        self.act_steps = 0
        self._write_tasks()

    @property
    def current_goal(self) -> tuple[float, float] | None:
        goals, i = self.goals, self.goal_index  # read once: the bus's status thread asks too
        return goals[i] if i < len(goals) else None

    def _write_tasks(self) -> None:
        learning = self.task == "learn" and self.current_goal is not None
        self.sim.set_input(name("learn_task"), 1.0 if learning else 0.0)
        self.sim.set_input(name("reach_task"), 1.0 if self.task == "reach" else 0.0)

    def reset(self) -> None:
        self.arm.phi = 0.0
        self.arm.speed = 0.0
        self.arm.at_target = False
        self.act_steps = 0
        self.hand_target[:] = np.nan
        for k in self._edges:
            self._edges[k] = False

    _STATE = ("goal_index", "task", "learning_acts", "reaches", "act_steps")

    def snapshot(self) -> dict:
        return {
            **{k: getattr(self, k) for k in self._STATE},
            "edges": dict(self._edges),
            "phi": self.arm.phi,
            "speed": self.arm.speed,
            "arm_rng": self.arm.rng.bit_generator.state,
            "goals": list(self.goals),
            "obstacles": list(self.obstacles),
            "at": self.arm.at_target,
        }

    def restore(self, state: dict) -> None:
        for k in self._STATE:
            setattr(self, k, state[k])
        self._edges = dict(state["edges"])
        self.arm.phi, self.arm.speed, self.arm.at_target = state["phi"], state["speed"], state["at"]
        self.arm.rng.bit_generator.state = state["arm_rng"]
        self.goals, self.obstacles = list(state["goals"]), list(state["obstacles"])
        self._write_tasks()

    def gaze_sigma(self, tilt: float) -> tuple[float, float]:
        """Widths [cells] of the gaze input at head tilt ``tilt``: the pan width grows with the tilt (see
        ReachingParams.gaze_pan_sigma_exponent), the tilt taken within the gaze field's tilt range."""
        p, axis = self.p, self.gaze_axes[1]
        t = min(max(float(tilt), axis.low), axis.high)
        return p.gaze_sigma[0] * (t / p.gaze_sigma_tilt) ** p.gaze_pan_sigma_exponent, p.gaze_sigma[1]

    # -- per step --------------------------------------------------------------------------------------------------

    def before_step(self, head_q: np.ndarray, hand_pos: np.ndarray) -> None:
        sim, p = self.sim, self.p
        sim.set_gauss("reach.gaze_input", center=_cells(self.gaze_axes, head_q), sigma=self.gaze_sigma(head_q[1]))
        sim.set_gauss("reach.hand_input", center=_cells(self.hand_axes, hand_pos))
        goal = self.current_goal if self.task == "learn" else None
        if goal is None:
            sim.set_gauss("reach.goal", amplitude=0.0)
        else:
            sim.set_gauss("reach.goal", amplitude=p.goal_amplitude, center=_cells(self.hand_axes, goal))
        cued = sim.output("perceptual")[self._fovea] @ sim.output("colour_cue")
        sim.set_input(name("fovea"), min(1.0, float(cued.max())))
        sim.set_input(name("hand_at_target"), 1.0 if self.arm.at_target else 0.0)
        c = sim.node(name("learn_window"))
        mismatch = sim.learning_rate("reach.map") * p.tau_learn / c if c > 0.5 else math.inf
        sim.set_input(name("learn_saturated"), 1.0 if mismatch < p.saturation else 0.0)

    def after_step(self, hand_pos: np.ndarray) -> np.ndarray:
        """Returns the hand velocity (vx, vy, 0) [m/s]."""
        sim = self.sim
        cells, _ = activation_centroid(
            sim.activation("reach.hand_target"), self._target_sigmoid, self.p.target_readout_level
        )
        self.hand_target = _values(self.hand_axes, cells)
        g, _ = centroid(sim.output("reach.gaze"))
        self.gaze = _values(self.gaze_axes, g)
        h, _ = centroid(sim.output("reach.hand"))
        self.hand = _values(self.hand_axes, h)
        velocity = self.arm.step(sim.dt, hand_pos[:2], self.hand_target, sim.node(name("move_hand")), self.obstacles)
        if self.task == "learn" and self.current_goal is not None:
            self.act_steps += 1
        if self._rising("cos_learn"):
            self.learning_acts += 1
            self.goal_index += 1
            self.act_steps = 0
            self._write_tasks()
        if self._rising("cos_reach"):
            self.reaches += 1
        return velocity

    def stalled(self) -> str | None:
        """The current learning act in words if it has run longer than ``ReachingParams.act_stall_s``, else None."""
        t = self.act_steps * self.sim.dt
        goal = self.current_goal
        if self.task != "learn" or goal is None or t <= self.p.act_stall_s:
            return None
        # The same words for the whole stall (the time so far is the counter org.act_steps): a reader can tell a
        # new stall from the old one by its text.
        return (
            f"learning act {self.learning_acts + 1} (goal ({goal[0]:.2f}, {goal[1]:.2f}) m) not done after "
            f"{self.p.act_stall_s:g} s of robot time (acts take ~3-4 s)"
        )

    def look_drive(self) -> float:
        """The "move head" intention's output: the looking system's look_task."""
        return self.sim.node(name("move_head"))

    def _rising(self, node: str) -> bool:
        on = self.sim.node(name(node)) > 0.5
        rising = on and not self._edges[node]
        self._edges[node] = on
        return rising

    def telemetry(self) -> tuple[dict[str, float], dict[str, tuple[float, ...]], dict[str, int]]:
        nodes = {name(n): self.sim.node(name(n)) for n in NODES}
        goal = self.current_goal if self.task == "learn" else None
        peaks = {
            "reach.hand_target_m": tuple(map(float, self.hand_target)),
            "reach.gaze_rad": tuple(map(float, self.gaze)),
            "reach.hand_m": tuple(map(float, self.hand)),
            "reach.goal_m": (math.nan, math.nan) if goal is None else goal,
            "reach.heading_rad": (float(self.arm.phi),),
        }
        counters = {
            "org.learning_acts": self.learning_acts,
            "org.reaches": self.reaches,
            "org.goals_left": max(0, len(self.goals) - self.goal_index),
            "org.act_steps": self.act_steps,
        }
        return nodes, peaks, counters
