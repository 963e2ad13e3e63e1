"""The looking system at run time: what flows between its fields each step, and the head command it produces.

Between two simulator steps (cedar's non-dynamic steps):

- the camera image becomes the perceptual field's input (:class:`~brain.perception.Retina`), the head joint angles a
  Gaussian input to the motor memory (rate-to-space code);
- the target's retinal offset r (cells from the image centre, taken when the saccade is triggered from the percept
  inside the target memory's peak, and held by the memory through the saccade) and the gain map's
  read-out M (2 x 5: linear and quadratic terms z(r) of the offset, see brain.gain_map) at target (x) motor memory
  scale the burst: v = M z(r) f(ebn) / A (A: the burst's integral);
- the integral of v since the saccade began, plus the motor memory's peak, is the gaze-prediction field's input;
- after the saccade, the percept inside the error field's peak, at e (cells from the centre), says which gain the
  saccade should have had (:meth:`AdaptiveGainMap.target_matrix`); the map moves towards it while ``adapt`` is on;
- while ``centre`` is on (the adaptation window of a task that asks for it), the gaze is pulled onto the target:
  dq/dt = c L e exp(-|e|^2 / 2 s^2) f(centre) (c, s: ``LookingParams.centring_rate``, ``centring_range``; L: the
  linear part of the gain that scaled the burst), an attractor at e = 0 with a basin of a few cells. The movement it
  made counts as what the saccade missed: the adaptation takes e + L^-1 (q - q_landing). In a sequence
  (``fovea_fallback``) a selection beyond that basin means the saccade landed on another object; e is then the
  percept nearest the fovea, the object the gaze rests on.
"""

from __future__ import annotations

import numpy as np

from brain.dnf import Simulator, check_tau
from brain.gain_map import AdaptiveGainMap
from brain.looking.architecture import LookingParams
from brain.perception import Retina, hue_bin
from brain.rate_code import block_pool, centroid
from lookreach.interfaces import CameraIntrinsics

NODES = ("select", "trigger", "opn", "ebn", "ibn", "sbg_done", "err_peak", "adapt", "centre", "eof")


class LookingSystem:
    def __init__(self, sim: Simulator, params: LookingParams = LookingParams()):
        self.sim = sim
        self.p = params
        check_tau("looking", "tau_adapt", params.tau_adapt, sim.dt)  # the gain map's Euler step, as the fields'
        self.retina = Retina(params.retina)
        X, Y, H = params.retina.shape
        self.centre = np.array([(X - 1) / 2, (Y - 1) / 2])
        br, bg = params.gain_blocks_retina, params.gain_blocks_gaze
        self._retina_cells = (X // br[0], Y // br[1])
        self._gaze_cells = (params.pan.cells // bg[0], params.tilt.cells // bg[1])
        self.gain = AdaptiveGainMap(
            self._retina_cells, self._gaze_cells, params.tau_adapt, params.gain_spread, params.gain_quadratic_scale
        )
        self.hue_share = False  # write the retina's hue shares into the input "hue_share" (sequences use it)
        self.gain_loaded = False  # a learned map was loaded: keep it when the camera's intrinsics arrive
        self.intrinsics: CameraIntrinsics | None = None
        self.integrated = np.zeros(2)
        self.command = np.zeros(2)
        self.predicted_gaze = np.full(2, np.nan)
        self.memory_gaze = np.full(2, np.nan)
        self.target_offset = np.full(2, np.nan)
        self.error = np.full(2, np.nan)
        self.gain_in_use = np.full((2, self.gain.terms), np.nan)
        self.gain_at_saccade = np.full((2, self.gain.terms), np.nan)
        self.corrected = np.zeros(2)  # gaze moved by the fixation correction since the saccade ended [rad]
        self._trigger_was_on = False
        self._eof_was_on = False
        self.fixations = 0  # completed saccade cycles (rising edges of eof)
        self.saccades = 0  # completed saccades (rising edges of sbg_done)
        self._done_was_on = False
        self.adapting = True  # the gain map adapts after saccades (Brain.set_mode decides per task)
        self.hue_weights: np.ndarray | None = None  # the error field's hue weighting (the saccade target's colour)
        # In a sequence (Brain.set_mode): a selection farther than this [cells] from the image centre is beyond the
        # correction's basin (the saccade landed on another object), and the correction centres the percept nearest
        # the fovea instead, the object the gaze rests on and the hand will reach. None: always the selection.
        self.fovea_fallback: float | None = None
        self.set_cue(None)

    # -- configuration ---------------------------------------------------------------------------------------------

    def naive_gains(self, intrinsics: CameraIntrinsics) -> tuple[float, float]:
        """The documented naive gains: ``naive_gain_factor`` times the angle of one retina cell [rad per cell], with
        the sign that turns the head towards a target at +x / +y (``motor_sign``); no cross-coupling."""
        X, Y, _ = self.p.retina.shape
        s = self.p.motor_sign
        return (
            s[0] * self.p.naive_gain_factor * (intrinsics.width / X) / intrinsics.fx,
            s[1] * self.p.naive_gain_factor * (intrinsics.height / Y) / intrinsics.fy,
        )

    def configure(self, intrinsics: CameraIntrinsics) -> None:
        """Take the camera's intrinsics; the first time (and unless a learned map was loaded) the map goes naive."""
        if self.intrinsics == intrinsics:
            return
        first = self.intrinsics is None
        self.intrinsics = intrinsics
        self.gain.set_naive(self.naive_gains(intrinsics), fill=first and not self.gain_loaded)

    def load_gain_map(self, W: np.ndarray) -> None:
        if W.shape != self.gain.W.shape:
            raise ValueError(f"gain map has shape {W.shape}, the looking system needs {self.gain.W.shape}")
        self.gain.W[...] = W
        self.gain_loaded = True

    def set_cue(self, hue_deg: float | None, width: float = 1.0) -> None:
        """Bias the perceptual field towards a colour (hue in degrees; a Gaussian ``width`` hue bins wide), or towards
        every colour (None)."""
        H = self.p.retina.hue_bins
        self.sim.set_input("ior_on", 1.0 if hue_deg is None else 0.0)
        self.sim.set_input("fovea_on", 1.0)
        if hue_deg is None:
            cue = np.ones(H)
        else:
            d = np.arange(H) - hue_bin(hue_deg, H)
            d = (d + H / 2) % H - H / 2
            cue = np.exp(-0.5 * (d / width) ** 2)
        self.sim.set_input("colour_cue", cue)

    def set_active(self, on: bool) -> None:
        """The intention to look (input of the behavioural organisation)."""
        self.sim.set_input("look_task", 1.0 if on else 0.0)

    _STATE = (
        "integrated",
        "command",
        "predicted_gaze",
        "memory_gaze",
        "target_offset",
        "error",
        "gain_in_use",
        "gain_at_saccade",
        "corrected",
    )

    def reset(self) -> None:
        """Forget the current saccade (the gain map, which is learned, is kept)."""
        self.integrated[:] = 0.0
        self.command[:] = 0.0
        self.corrected[:] = 0.0
        for name in ("predicted_gaze", "memory_gaze", "target_offset", "error", "gain_in_use", "gain_at_saccade"):
            getattr(self, name)[:] = np.nan
        self._trigger_was_on = self._eof_was_on = self._done_was_on = False
        self.hue_weights = None  # sim.reset() restores the input to every hue

    def snapshot(self) -> dict:
        state = {k: getattr(self, k).copy() for k in self._STATE}
        flags = (self._trigger_was_on, self._eof_was_on, self._done_was_on, self.fixations, self.saccades)
        state.update(
            W=self.gain.W.copy(),
            naive=self.gain.naive,
            loaded=self.gain_loaded,
            intrinsics=self.intrinsics,
            flags=flags,
            hue_weights=self.hue_weights,
        )  # never written in place
        return state

    def restore(self, state: dict) -> None:
        for k in self._STATE:
            setattr(self, k, state[k].copy())
        self.gain.W[...] = state["W"]
        self.gain.naive, self.gain_loaded, self.intrinsics = state["naive"], state["loaded"], state["intrinsics"]
        (self._trigger_was_on, self._eof_was_on, self._done_was_on, self.fixations, self.saccades) = state["flags"]
        self.hue_weights = state["hue_weights"]  # the input itself is restored with the simulator's state

    # -- per step --------------------------------------------------------------------------------------------------

    def before_step(self, image: np.ndarray, head_q: np.ndarray, intrinsics: CameraIntrinsics) -> None:
        self.configure(intrinsics)
        self.sim.set_input("camera", self.retina(image))
        if self.hue_share:
            self.sim.set_input("hue_share", self.retina.share)
        p = self.p
        self.sim.set_gauss("head_position", center=(p.pan.to_cell(head_q[0]), p.tilt.to_cell(head_q[1])))
        if np.isfinite(self.memory_gaze).all():
            g = self.memory_gaze + self.integrated
            self.sim.set_gauss("prediction_input", amplitude=6.0, center=(p.pan.to_cell(g[0]), p.tilt.to_cell(g[1])))
        else:
            self.sim.set_gauss("prediction_input", amplitude=0.0)

    def after_step(self) -> np.ndarray:
        """Read the fields after a step; returns the head velocity command (pan, tilt) [rad/s]."""
        sim, p = self.sim, self.p
        dt = sim.dt
        f_target = sim.output("target_memory")
        trigger_on = sim.node("trigger") > 0.5
        if trigger_on and not self._trigger_was_on:
            # The saccade's target offset, taken when it is triggered: the percept inside the target memory's peak
            # (unbiased by the fields' interactions), or the memory itself when the object is already gone.
            r, mass = centroid(self._percept() * f_target, threshold=0.05)
            if mass <= 0.0:
                r, _ = centroid(f_target)
            self.target_offset = r - self.centre
            self._take_target_hues(f_target)
        elif not (trigger_on or sim.node("sbg_done") > 0.5):
            r, _ = centroid(f_target)
            self.target_offset = r - self.centre
            self._set_hue_weights(None)
        a = block_pool(f_target, p.gain_blocks_retina)
        b = block_pool(sim.output("motor_memory"), p.gain_blocks_gaze)
        mem, _ = centroid(sim.output("motor_memory"))
        self.memory_gaze = np.array([p.pan.to_value(mem[0]), p.tilt.to_value(mem[1])])
        pred, _ = centroid(sim.output("gaze_prediction"))
        self.predicted_gaze = np.array([p.pan.to_value(pred[0]), p.tilt.to_value(pred[1])])

        if trigger_on and not self._trigger_was_on:
            self.integrated[:] = 0.0
        self._trigger_was_on = trigger_on

        M = self.gain.readout(a, b) if self.intrinsics is not None else None
        self.gain_in_use = M if M is not None else np.full((2, self.gain.terms), np.nan)
        ebn = sim.node("ebn")
        if M is not None and np.isfinite(self.target_offset).all():
            self.command = self.gain.amplitude(M, self.target_offset) * (ebn / p.burst_integral)
        else:
            self.command = np.zeros(2)
        self.integrated += self.command * dt

        # The error field selects the target after the saccade (biased towards the fovea); the position is read from
        # the unbiased percept inside the selected region.
        if sim.node("sbg_done") > 0.5:  # the error field only has input after a saccade
            e, _ = centroid(self._percept(self.hue_weights) * sim.output("error"), threshold=0.05)
            self.error = e - self.centre
        else:
            self.error[:] = np.nan
        if sim.node("sbg_done") > 0.5 and not self._done_was_on:
            self.gain_at_saccade = self.gain_in_use.copy()  # what scaled the burst that just ended
            self.corrected[:] = 0.0
        error_known = np.isfinite(self.error).all() and np.isfinite(self.gain_at_saccade).all()
        centre = sim.node("centre")
        if centre > 0.01 and error_known:  # below that the node rests (centre_on off): no movement at all
            e = self.error
            if self.fovea_fallback is not None and float(e @ e) > self.fovea_fallback**2:
                e = self._nearest_percept(self.fovea_fallback, e)
            basin = np.exp(-0.5 * float(e @ e) / p.centring_range**2)
            v = p.centring_rate * centre * basin * (self.gain_at_saccade[:, :2] @ e)
            self.command = self.command + v
            self.integrated += v * dt
            self.corrected += v * dt
        if self.adapting and np.isfinite(self.target_offset).all() and error_known:
            e = self.error
            if np.any(self.corrected):  # the error the saccade left, before the correction moved the gaze
                e = e + np.linalg.lstsq(self.gain_at_saccade[:, :2], self.corrected, rcond=None)[0]
            M_star = self.gain.target_matrix(self.gain_at_saccade, self.target_offset, e, p.error_offset)
            self.gain.adapt(dt, sim.node("adapt"), M_star, a, b)

        done_on = sim.node("sbg_done") > 0.5
        if done_on and not self._done_was_on:
            self.saccades += 1
        self._done_was_on = done_on
        eof_on = sim.node("eof") > 0.5
        if eof_on and not self._eof_was_on:
            self.fixations += 1
        self._eof_was_on = eof_on
        return self.command

    def _nearest_percept(self, radius: float, default: np.ndarray) -> np.ndarray:
        """Offset [cells] of the percept (any colour) within ``radius`` of the image centre; ``default`` if none."""
        X, Y = self.p.retina.shape[:2]
        x, y = np.ogrid[:X, :Y]
        disc = (x - self.centre[0]) ** 2 + (y - self.centre[1]) ** 2 <= radius**2
        r, mass = centroid(self._percept() * disc, threshold=0.05)
        return r - self.centre if mass > 0.0 else default

    def _percept(self, hue_weights: np.ndarray | None = None) -> np.ndarray:
        """The perceptual field's output summed over hue (where the objects are in the image), each hue weighted
        if ``hue_weights`` is given; as a matrix-vector product, ~10x faster than numpy's sum over the short axis."""
        out = self.sim.output("perceptual")
        w = np.ones(out.shape[2], out.dtype) if hue_weights is None else hue_weights.astype(out.dtype)
        return (out.reshape(-1, out.shape[2]) @ w).reshape(out.shape[:2])

    def _take_target_hues(self, f_target: np.ndarray) -> None:
        """At the trigger: the hue profile of the percept inside the target memory's peak becomes the error
        field's hue weighting for this saccade."""
        floor = self.p.error_hue_floor
        if floor is None:
            return
        out = self.sim.output("perceptual")
        profile = f_target.reshape(-1).astype(out.dtype) @ out.reshape(-1, out.shape[2])
        top = float(profile.max())
        self._set_hue_weights((profile >= floor * top).astype(float) if top > 0 else None)

    def _set_hue_weights(self, w: np.ndarray | None) -> None:
        if self.p.error_hue_floor is None:
            return
        if w is None:
            if self.hue_weights is None:
                return
            self.hue_weights = None
            self.sim.set_input("error_hues", 1.0)
        else:
            self.hue_weights = w
            X, Y, H = self.p.retina.shape
            self.sim.set_input("error_hues", np.broadcast_to(w, (X, Y, H)))

    def telemetry(self) -> tuple[dict[str, float], dict[str, tuple[float, ...]], dict[str, int]]:
        nodes = {f"look.{n}": self.sim.node(n) for n in NODES}
        peaks = {
            "look.target_offset_cells": tuple(map(float, self.target_offset)),
            "look.motor_memory_rad": tuple(map(float, self.memory_gaze)),
            "look.predicted_gaze_rad": tuple(map(float, self.predicted_gaze)),
            "look.gain": tuple(map(float, self.gain_in_use.reshape(-1))),
        }
        return nodes, peaks, {"look.saccades": self.saccades, "look.fixations": self.fixations}
