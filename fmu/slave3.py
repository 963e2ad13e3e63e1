"""The FMI 3.0 co-simulation unit (pythonfmu3): the same brain as :mod:`fmu.slave2`, with array variables.

Arrays are single variables here (``retina`` is one Float64 of dimensions 48 x 64 x 3, ``head_q`` one of 2). As for
the FMI 2.0 unit, get/set go through one numpy index into the brain unit's storage, outputs are ``initial="exact"``,
and the whole brain is saved and restored by get/set FMU state.
"""

from __future__ import annotations

from xml.etree.ElementTree import Element

import numpy as np
from pythonfmu3 import Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult
from pythonfmu3.unit import Unit
from pythonfmu3.variables import Boolean, Dimension, Float64, Int32, String

from fmu import state_bytes
from fmu.brain_unit import BrainUnit, UnitError
from fmu.variables import MODEL_NAME, UNITS, Var

_TYPES = {"Real": Float64, "Integer": Int32, "Boolean": Boolean, "String": String}


class LookReachBrain(Fmi3Slave):
    def __init__(self, **kwargs):
        state_bytes.forget_unreadable()  # instantiate and reset are calls too
        super().__init__(**kwargs)
        self.modelName = MODEL_NAME
        self.author = "lookreach"
        self.description = (
            "Dynamic Neural Field brain of a robot that learns to look and to reach (lookreach): "
            "camera retina and proprioception in, head and hand velocity commands out"
        )
        self.license = "BSD-3-Clause"
        self.version = "0.1.0"
        self.unit = BrainUnit(self.resources)
        used = sorted({v.unit for v in self.unit.table if v.unit})
        self.register_units([Unit(name, factor=UNITS[name][1], **UNITS[name][0]) for name in used])
        # Value reference -> flat indices into unit.reals (Float64) / variable (every type).
        self._index: list[np.ndarray] = []
        self._var: list[Var] = []
        for v in self.unit.table:
            self._register(v)

    def _register(self, v: Var) -> None:
        kw = dict(
            causality=getattr(Fmi3Causality, v.causality),
            variability=getattr(Fmi3Variability, v.variability),
            description=v.description,
        )
        if v.causality == "output":
            kw["initial"] = Fmi3Initial.exact
        if v.shape:
            kw["dimensions"] = [Dimension(start=str(n)) for n in v.shape]
        if v.type == "Real":
            kw["unit"] = v.unit
            off = self.unit.offset[v.name]
            idx = np.arange(off, off + v.size, dtype=np.intp)
            getter = (lambda i=idx: self.unit.reals[i].tolist()) if v.shape else (lambda i=off: self.unit.reals[i])
        else:
            idx = np.empty(0, dtype=np.intp)
            getter = lambda n=v.name: self.unit.get_value(n)  # noqa: E731
        var = _TYPES[v.type](v.name, **kw)
        var.getter = getter
        self._index.append(idx)
        self._var.append(v)
        self.register_variable(var, nested=False)

    # -- values ----------------------------------------------------------------------------------------------------

    def _flat(self, vrs) -> np.ndarray:
        for vr in vrs:
            if self._var[vr].type != "Real":
                raise TypeError(f"value reference {vr} ({self._var[vr].name}) is not a Float64")
        return np.concatenate([self._index[vr] for vr in vrs]) if len(vrs) else np.empty(0, dtype=np.intp)

    def _checked(self, vr: int, kind: str) -> str:
        v = self._var[vr]
        if v.type != kind:
            raise TypeError(f"value reference {vr} ({v.name}) is not of type {kind}")
        return v.name

    def _set_floats(self, vrs, values) -> None:
        flat = self._flat(vrs)
        if len(values) != flat.size:
            raise UnitError(f"set_float64: {len(values)} values for {flat.size} elements")
        self.unit.set_reals(flat, values)

    def _get(self, vrs, kind: str, cast):
        return [cast(self.unit.get_value(self._checked(vr, kind))) for vr in vrs]

    def _set(self, vrs, values, kind: str) -> None:
        self.unit.set_values([self._checked(vr, kind) for vr in vrs], values)

    # Every call from pythonfmu3 goes through _guard: no exception may reach it (see fmu.brain_unit).

    def _guard(self, fn, *args, default=None):
        state_bytes.forget_unreadable()
        try:
            return fn(*args)
        except Exception as err:  # noqa: BLE001
            self.log(self.unit.reject(err), Fmi3Status.error)
            return default

    def get_float64(self, vrs):
        n = sum(int(self._index[vr].size) or 1 for vr in vrs)
        return self._guard(lambda: self.unit.get_reals(self._flat(vrs)).tolist(), default=[0.0] * n)

    def set_float64(self, vrs, values):
        self._guard(self._set_floats, vrs, values)

    def get_int32(self, vrs):
        return self._guard(self._get, vrs, "Integer", int, default=[0] * len(vrs))

    def set_int32(self, vrs, values):
        self._guard(self._set, vrs, values, "Integer")

    def get_boolean(self, vrs):
        return self._guard(self._get, vrs, "Boolean", bool, default=[False] * len(vrs))

    def set_boolean(self, vrs, values):
        self._guard(self._set, vrs, values, "Boolean")

    def get_string(self, vrs):
        return self._guard(self._get, vrs, "String", str, default=[""] * len(vrs))

    def set_string(self, vrs, values):
        self._guard(self._set, vrs, values, "String")

    # -- life cycle ------------------------------------------------------------------------------------------------

    def setup_experiment(self, start_time):
        self._guard(self.unit.setup, start_time)

    def exit_initialization_mode(self):
        self._guard(self.unit.initialize)

    def do_step(self, current_time, step_size):
        state_bytes.forget_unreadable()
        try:
            self.unit.do_step(current_time, step_size)
            return Fmi3StepResult()
        except Exception as err:  # noqa: BLE001
            message = str(err) if isinstance(err, UnitError) else f"{type(err).__name__}: {err}"
            self.log(message, Fmi3Status.error)
            return Fmi3StepResult(status=Fmi3Status.error)

    def terminate(self):
        self._guard(self.unit.terminate)

    def _get_fmu_state(self):
        return self._guard(self.unit.get_state)

    def _set_fmu_state(self, state):
        self._guard(self.unit.set_state, state)

    # pythonfmu calls these two on the class, not the instance; neither raises (fmu.state_bytes).
    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        return state_bytes.to_bytes(state)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        return state_bytes.from_bytes(data)

    # -- model description ----------------------------------------------------------------------------------------

    def to_xml(self, model_options=None) -> Element:
        root = super().to_xml(model_options or {})
        for el in root.find("ModelVariables"):
            v = self._var[int(el.get("valueReference"))]
            if v.shape and v.type == "Real":
                # pythonfmu3 cuts start strings longer than 1000 characters down to their first character.
                el.set("start", " ".join(repr(float(x)) for x in self.unit.real[v.name]))
            if v.type in ("Real", "Integer"):
                if v.min is not None:
                    el.set("min", repr(float(v.min)) if v.type == "Real" else str(v.min))
                if v.max is not None:
                    el.set("max", repr(float(v.max)) if v.type == "Real" else str(v.max))
        return root
