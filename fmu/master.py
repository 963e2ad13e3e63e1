"""A co-simulation master: the brain FMU (FMI 2.0, through fmpy's FMU2Slave) and the simulated body stepped together.

:class:`FmuController` makes the unit look like :class:`brain.controller.Brain` - ``step(observation) -> (command,
telemetry)``, the :class:`lookreach.interfaces.Controller` protocol - so :func:`run_loop` drives the in-process Brain
and the FMU the same way. :class:`MasterRig` puts the unit and a body behind the surface of the experiments' rigs
(``experiments.rig``: ``step() -> Telemetry``, scene edits, the brain's mode, the robot's kinematics), so the
experiments' drivers (``experiments.reach.run_reach``, ...) run on the master as on the in-process and the bus rigs.

Order within a control period (Gauss-Seidel, as the in-process loop): the unit gets the observation at ``t`` and
steps ``[t, t + dt]``; its outputs are the command it computed from that observation; the body then applies this
command for ``[t, t + dt]``. (A Jacobi master would apply it one period later.)

The retina input is the camera image shrunk to the retina's size by area averaging, the same operation the brain
applies to a full image, so the unit sees exactly what an in-process brain sees.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from fmu.variables import MODES, Retina
from lookreach.interfaces import Command, Controller, Observation, Telemetry


class BulkReals:
    """fmi2SetReal / fmi2GetReal for a fixed list of value references, straight from / into numpy buffers (fmpy's
    ``setReal`` builds a ctypes array from a Python list on every call: ~3 ms for the 9228 inputs)."""

    def __init__(self, slave, vrs: list[int]):
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference

        self.slave = slave
        self._vr = (fmi2ValueReference * len(vrs))(*vrs)
        self.values = np.zeros(len(vrs))
        self._buf = (fmi2Real * len(vrs)).from_buffer(self.values)

    def set(self, values: np.ndarray) -> None:
        self.values[:] = values
        self.slave.fmi2SetReal(self.slave.component, self._vr, len(self._vr), self._buf)

    def get(self) -> np.ndarray:
        self.slave.fmi2GetReal(self.slave.component, self._vr, len(self._vr), self._buf)
        return self.values.copy()


def retina_vector(image: np.ndarray, retina: Retina) -> np.ndarray:
    """The FMU's retina input for a camera image: area-averaged to the retina's size, RGB row-major, value / 255."""
    small = cv2.resize(image, (retina.width, retina.height), interpolation=cv2.INTER_AREA)
    return small.reshape(-1).astype(float) / 255.0


@dataclass(frozen=True)
class Trajectory:
    """One closed-loop run: per control period the observation time, head/arm/hand state before the command, the
    command, and the node activations."""

    time: np.ndarray
    head_q: np.ndarray
    hand_pos: np.ndarray
    head_velocity: np.ndarray
    hand_velocity: np.ndarray
    nodes: dict[str, np.ndarray] = field(default_factory=dict)


def run_loop(controller: Controller, body, steps: int) -> Trajectory:
    """``steps`` control periods of ``controller`` against ``body`` (a :class:`body.Body`), from ``body.reset()``."""
    obs = body.reset()
    rows: dict[str, list] = {k: [] for k in ("time", "head_q", "hand_pos", "head_velocity", "hand_velocity")}
    nodes: dict[str, list[float]] = {}
    for _ in range(steps):
        cmd, tel = controller.step(obs)
        for k, x in (
            ("time", obs.time),
            ("head_q", obs.head_q),
            ("hand_pos", obs.hand_pos),
            ("head_velocity", cmd.head_velocity),
            ("hand_velocity", cmd.hand_velocity),
        ):
            rows[k].append(np.copy(x))
        for name, value in tel.nodes.items():
            nodes.setdefault(name, []).append(value)
        obs = body.step(cmd)
    return Trajectory(**{k: np.array(v) for k, v in rows.items()}, nodes={k: np.array(v) for k, v in nodes.items()})


class FmuController:
    """The FMI 2.0 brain unit behind the Controller protocol (one unit instance, hosted by fmpy in this process).

    ``dt`` is the communication step (the body's control period); ``parameters`` are set before initialisation
    (e.g. ``{"seed": 1, "maps_path": "maps.npz"}``).
    """

    def __init__(
        self,
        fmu_path: str | Path,
        dt: float,
        mode: str = "look",
        cue_hue: float | None = None,
        parameters: dict[str, float | int | bool | str] | None = None,
        instance_name: str = "brain",
    ):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self._check_mode(mode)
        self.dt = dt
        md = read_model_description(str(fmu_path))
        self._vars = {v.name: v for v in md.modelVariables}
        self.vr = {n: v.valueReference for n, v in self._vars.items()}
        last = max((n for n in self.vr if n.startswith("retina[")), key=lambda n: self.vr[n])
        rows, cols, _ = (int(x) for x in last[len("retina[") : -1].split(","))
        self.retina = Retina(width=cols, height=rows)
        self._unzipped = extract(str(fmu_path))
        self.slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self._unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        try:
            self.slave.instantiate(loggingOn=True)
        except BaseException:
            shutil.rmtree(self._unzipped, ignore_errors=True)
            raise
        self._closed = False
        self._parameters = dict(parameters or {})
        if cue_hue is not None:
            self._parameters.update(use_cue=True, cue_hue=float(cue_hue))
        self._mode = MODES.index(mode)
        try:
            self._initialize()
        except BaseException:  # a refused parameter, say: free the instance and the unzipped unit before raising
            self.close(terminate=False)
            raise
        self._inputs = (
            [f"head_q[{i}]" for i in (1, 2)]
            + [f"arm_q[{i}]" for i in range(1, 8)]
            + [f"hand_pos[{i}]" for i in (1, 2, 3)]
            + [f"retina[{r},{c},{k}]" for r in range(1, rows + 1) for c in range(1, cols + 1) for k in (1, 2, 3)]
        )
        self._in = BulkReals(self.slave, [self.vr[n] for n in self._inputs])
        self._out_names = [n for n, v in self._vars.items() if v.causality == "output" and v.type == "Real"]
        self._out = BulkReals(self.slave, [self.vr[n] for n in self._out_names])
        # Telemetry: peaks (Real elements "peaks.<name>[i]" with a Boolean "peak_valid.<name>") and counters.
        index = {n: i for i, n in enumerate(self._out_names)}
        self._peaks = {n[len("peak_valid.") :]: [] for n in self._vars if n.startswith("peak_valid.")}
        for n in self._out_names:
            if n.startswith("peaks."):
                self._peaks[n[len("peaks.") : n.rindex("[")]].append(index[n])
        self._valid_vrs = [self.vr[f"peak_valid.{n}"] for n in self._peaks]
        self._counters = [n[len("counters.") :] for n in self._vars if n.startswith("counters.")]
        self._counter_vrs = [self.vr[f"counters.{n}"] for n in self._counters]

    @staticmethod
    def _check_mode(mode: str) -> None:
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r} (known: {', '.join(MODES)})")

    def _initialize(self) -> None:
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for name, value in self._parameters.items():
            self.set(name, value)
        self.set("mode", self._mode)
        self.slave.exitInitializationMode()
        self.time = 0.0

    def set(self, name: str, value: float | int | bool | str) -> None:
        kind = self._vars[name].type
        setter = {
            "Real": self.slave.setReal,
            "Integer": self.slave.setInteger,
            "Boolean": self.slave.setBoolean,
            "String": self.slave.setString,
        }[kind]
        setter([self.vr[name]], [value])

    def step(self, obs: Observation) -> tuple[Command, Telemetry]:
        self._in.set(np.concatenate([obs.head_q, obs.arm_q, obs.hand_pos, retina_vector(obs.image, self.retina)]))
        # The unit counts internal steps from the start time; the observation time is the communication point.
        if not math.isclose(obs.time, self.time, abs_tol=1e-6):
            raise ValueError(f"observation at t = {obs.time} s, the unit is at {self.time} s")
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=self.dt)
        self.time += self.dt
        values = self._out.get().tolist()
        out = dict(zip(self._out_names, values, strict=True))
        cmd = Command(
            head_velocity=[out["head_velocity[1]"], out["head_velocity[2]"]],
            hand_velocity=[out[f"hand_velocity[{i}]"] for i in (1, 2, 3)],
        )
        nodes = {n[len("nodes.") :]: x for n, x in out.items() if n.startswith("nodes.")}
        gates = {n[len("gates.") :]: x for n, x in out.items() if n.startswith("gates.")}
        # A peak that does not exist is NaN, as in the brain's own telemetry (the unit outputs 0 and valid = false).
        valid = self.slave.getBoolean(self._valid_vrs) if self._valid_vrs else []
        peaks = {
            n: tuple(values[i] for i in idx) if ok else (math.nan,) * len(idx)
            for (n, idx), ok in zip(self._peaks.items(), valid, strict=True)
        }
        counts = self.slave.getInteger(self._counter_vrs) if self._counter_vrs else []
        counters = {n: int(c) for n, c in zip(self._counters, counts, strict=True)}
        return cmd, Telemetry(time=obs.time, nodes=nodes, peaks=peaks, gates=gates, counters=counters)

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        """The brain's task from the next step on (the ``mode`` input; ``cue_hue`` sets the tunable colour cue, None
        switches it off). Kept over :meth:`reset`."""
        self._check_mode(mode)
        self._mode = MODES.index(mode)
        self._parameters.update(use_cue=cue_hue is not None)
        if cue_hue is not None:
            self._parameters["cue_hue"] = float(cue_hue)
        self.set("mode", self._mode)
        self.set("use_cue", cue_hue is not None)
        if cue_hue is not None:
            self.set("cue_hue", float(cue_hue))

    def reset(self) -> None:
        """fmi2Reset (the unit goes back to its instantiated state), then the same initialisation as at the start.
        Unlike ``Brain.reset``, what the unit learned since then is gone: it starts again from ``maps_path``."""
        self.slave.reset()
        self._initialize()

    def close(self, terminate: bool = True) -> None:
        """fmi2Terminate (which writes ``maps_save_path``), then free the instance and remove the unzipped unit, also
        if terminating fails."""
        if not self._closed:
            self._closed = True
            try:
                if terminate:
                    self.slave.terminate()
            finally:
                try:
                    self.slave.freeInstance()
                finally:
                    shutil.rmtree(self._unzipped, ignore_errors=True)

    def __enter__(self) -> FmuController:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class MasterRig:
    """The brain unit and a simulated body (``body.Body``) stepped together in this process, behind the rig surface of
    ``experiments.rig`` (``step() -> Telemetry``, ``add`` / ``remove`` scene objects, ``set_mode``, ``kinematics``;
    ``brain``, ``body`` and ``obs`` as the in-process rig has them). Learned maps come in through the unit's
    ``maps_path`` parameter and go out through ``maps_save_path`` (written at :meth:`close`).

    Each ``step`` is one control period: the unit steps on the current observation, the body applies its command
    and renders the next observation (a scene edit shows in the image of the next observation, as on the bus).
    """

    def __init__(
        self,
        fmu_path: str | Path,
        *,
        mode: str = "idle",
        cue_hue: float | None = None,
        parameters: dict[str, float | int | bool | str] | None = None,
        body_config=None,
        scene=None,
    ):
        from body import Body, BodyConfig, Scene

        self.body = Body(body_config or BodyConfig(), scene=scene if scene is not None else Scene())
        self.kinematics = self.body.kinematics
        self.brain = FmuController(fmu_path, dt=self.body.config.dt, mode=mode, cue_hue=cue_hue, parameters=parameters)
        self.obs = self.body.reset()

    def step(self) -> Telemetry:
        command, telemetry = self.brain.step(self.obs)
        self.obs = self.body.step(command)
        return telemetry

    def add(self, obj) -> None:
        self.body.scene.add(obj)

    def remove(self, name: str) -> None:
        if name in self.body.scene:
            self.body.scene.remove(name)

    def reset(self) -> None:
        """The unit (fmi2Reset, then initialised again) and the body back to the start. The unit's maps come from its
        ``maps_path`` parameter again: unlike the other rigs' reset, it forgets what it learned since the start."""
        self.brain.reset()
        self.obs = self.body.reset()

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        self.brain.set_mode(mode, cue_hue)

    def close(self) -> None:
        self.brain.close()

    def __enter__(self) -> MasterRig:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
