"""Hosting the FMI 2.0 unit in this process with fmpy, for the tests that drive it call by call."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from fmu.hosts import inputs_at
from fmu.master import BulkReals


class Unit2:
    """One FMI 2.0 instance: ``set_inputs(k)`` from the hosts' schedule, ``step(t, h)``, ``outputs()``."""

    def __init__(self, path: Path, name: str = "unit", start_time: float = 0.0, **parameters):
        md = read_model_description(str(path))
        self.vars = {v.name: v for v in md.modelVariables}
        self.vr = {n: v.valueReference for n, v in self.vars.items()}
        self._dir = extract(str(path))
        self.slave = FMU2Slave(
            guid=md.guid, unzipDirectory=self._dir, modelIdentifier="LookReachBrain", instanceName=name
        )
        self.slave.instantiate(loggingOn=True)
        self.retina_shape = tuple(
            int(x)
            for x in max((n for n in self.vr if n.startswith("retina[")), key=lambda n: self.vr[n])[7:-1].split(",")
        )
        self.real_inputs = (
            [f"head_q[{i}]" for i in (1, 2)]
            + [f"arm_q[{i}]" for i in range(1, 8)]
            + [f"hand_pos[{i}]" for i in (1, 2, 3)]
            + [f"retina[{r + 1},{c + 1},{k + 1}]" for r, c, k in np.ndindex(*self.retina_shape)]
        )
        self.out_names = [n for n, v in self.vars.items() if v.causality == "output" and v.type == "Real"]
        self._in = BulkReals(self.slave, [self.vr[n] for n in self.real_inputs])
        self._out = BulkReals(self.slave, [self.vr[n] for n in self.out_names])
        self.initialize(start_time, **parameters)

    def initialize(self, start_time: float = 0.0, **parameters) -> None:
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        for name, value in parameters.items():
            self.set(name, value)
        self.slave.exitInitializationMode()

    def set(self, name: str, value) -> None:
        kind = self.vars[name].type
        fn = {
            "Real": self.slave.setReal,
            "Integer": self.slave.setInteger,
            "Boolean": self.slave.setBoolean,
            "String": self.slave.setString,
        }[kind]
        fn([self.vr[name]], [value])

    def get(self, name: str):
        kind = self.vars[name].type
        fn = {
            "Real": self.slave.getReal,
            "Integer": self.slave.getInteger,
            "Boolean": self.slave.getBoolean,
            "String": self.slave.getString,
        }[kind]
        return fn([self.vr[name]])[0]

    def set_inputs(self, k: int, steps: int = 100, shift: int = 0) -> dict:
        """Inputs of the hosts' schedule at point ``k``; ``shift`` moves the red object (another scene)."""
        inputs = inputs_at(k, steps, self.retina_shape)
        retina = inputs["retina"]
        if shift:
            retina = np.roll(retina.reshape(self.retina_shape), shift, axis=1).ravel()
        self._in.set(np.concatenate([inputs["head_q"], inputs["arm_q"], inputs["hand_pos"], retina]))
        self.set("mode", inputs["mode"])
        return inputs

    def step(self, t: float, h: float) -> None:
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def outputs(self) -> np.ndarray:
        return self._out.get()

    def output(self, name: str) -> float:
        return float(self.outputs()[self.out_names.index(name)])

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> Unit2:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
