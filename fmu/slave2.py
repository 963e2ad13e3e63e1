"""The FMI 2.0 co-simulation unit (pythonfmu): the brain of :mod:`fmu.brain_unit` behind pythonfmu's Fmi2Slave.

This file is the pythonfmu script: ``fmu.build`` passes it to pythonfmu's builder, which imports it at build time (the
class is instantiated once to write the model description) and loads it from the FMU's resources at run time.

What pythonfmu 0.7 does not do and this class adds: units (``UnitDefinitions`` and ``unit=``), ``min``/``max``, fast
bulk get/set (one numpy index instead of one Python call per scalar), and get/set/serialise FMU state of the whole
brain. Outputs are ``initial="exact"`` (zero before the first step), so ModelStructure needs no InitialUnknowns.
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Status
from pythonfmu.variables import Boolean, Integer, Real, String

from fmu import state_bytes
from fmu.brain_unit import BrainUnit, UnitError
from fmu.variables import MODEL_NAME, UNITS, Var

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
#: Reserved value reference (not in the model description) through which the unit's front library
#: (fmu/status_shim.c) asks whether the call served last was rejected, to return fmi2Error for it.
STATUS_VR = 2**32 - 1


class LookReachBrain(Fmi2Slave):
    author = "lookreach"
    description = (
        "Dynamic Neural Field brain of a robot that learns to look and to reach (lookreach): camera retina "
        "and proprioception in, head and hand velocity commands out"
    )
    license = "BSD-3-Clause"
    version = "0.1.0"

    def __init__(self, **kwargs):
        state_bytes.forget_unreadable()  # instantiate and reset are calls too
        super().__init__(**kwargs)
        self.modelName = MODEL_NAME
        self.unit = BrainUnit(self.resources)
        # Value reference -> flat index into unit.reals (Reals) or variable name (other types); -1 for "not a Real".
        self._flat: list[int] = []
        self._name: dict[int, str] = {}
        for v in self.unit.table:
            if v.causality != "independent":
                self._register(v)
        self._flat_arr = np.array(self._flat, dtype=np.intp)
        self._units = {v.unit for v in self.unit.table if v.unit}
        self._rejected = False  # the call served last was rejected (read and cleared through STATUS_VR)

    def _register(self, v: Var) -> None:
        base = self.unit.offset.get(v.name)
        for i, name in enumerate(v.element_names()):
            kw = dict(
                causality=getattr(Fmi2Causality, v.causality),
                variability=getattr(Fmi2Variability, v.variability),
                description=v.description,
            )
            if v.causality == "output":
                kw["initial"] = Fmi2Initial.exact
            var = _TYPES[v.type](name, **kw)
            # Getters are needed by pythonfmu at build time (start values); set/get at run time go through the bulk
            # overrides below.
            if v.type == "Real":
                flat = base + i
                var.getter = lambda f=flat: self.unit.reals[f]
                self._flat.append(flat)
            else:
                var.getter = lambda n=v.name: self.unit.get_value(n)
                self._flat.append(-1)
            self._name[len(self._flat) - 1] = v.name
            self.register_variable(var, nested=False)

    # -- values ----------------------------------------------------------------------------------------------------

    def _reals(self, vrs) -> np.ndarray:
        flat = self._flat_arr[np.asarray(vrs, dtype=np.intp)]
        if np.any(flat < 0):
            raise TypeError(f"value references {np.asarray(vrs)[flat < 0].tolist()} are not Reals")
        return flat

    def _get(self, vrs, kind: str):
        return [self.unit.get_value(self._checked(vr, kind)) for vr in vrs]

    def _set(self, vrs, values, kind: str) -> None:
        self.unit.set_values([self._checked(vr, kind) for vr in vrs], values)

    def _checked(self, vr: int, kind: str) -> str:
        name = self._name[vr]
        if self.unit.vars[name].type != kind:
            raise TypeError(f"value reference {vr} ({name}) is not of type {kind}")
        return name

    # Every call from pythonfmu goes through _guard: no exception may reach pythonfmu (see fmu.brain_unit).

    def _guard(self, fn, *args, default=None):
        self._rejected = False
        state_bytes.forget_unreadable()
        try:
            return fn(*args)
        except Exception as err:  # noqa: BLE001
            self._rejected = True
            self.log(self.unit.reject(err), Fmi2Status.error)
            return default

    def get_real(self, vrs):
        return self._guard(lambda: self.unit.get_reals(self._reals(vrs)).tolist(), default=[0.0] * len(vrs))

    def set_real(self, vrs, values):
        self._guard(lambda: self.unit.set_reals(self._reals(vrs), values))

    def get_integer(self, vrs):
        if len(vrs) == 1 and vrs[0] % 2**32 == STATUS_VR:  # pythonfmu hands value references over as signed ints
            rejected, self._rejected = self._rejected, False
            unreadable = state_bytes.take_unreadable()  # a deserialise just before (it runs on the class)
            if unreadable:
                self.log(f"deserialise FMU state: {unreadable}; nothing changed", Fmi2Status.error)
            return [int(rejected or unreadable is not None)]
        return self._guard(lambda: [int(x) for x in self._get(vrs, "Integer")], default=[0] * len(vrs))

    def set_integer(self, vrs, values):
        self._guard(self._set, vrs, values, "Integer")

    def get_boolean(self, vrs):
        return self._guard(lambda: [bool(x) for x in self._get(vrs, "Boolean")], default=[False] * len(vrs))

    def set_boolean(self, vrs, values):
        self._guard(self._set, vrs, values, "Boolean")

    def get_string(self, vrs):
        return self._guard(lambda: [str(x) for x in self._get(vrs, "String")], default=[""] * len(vrs))

    def set_string(self, vrs, values):
        self._guard(self._set, vrs, values, "String")

    # -- life cycle ------------------------------------------------------------------------------------------------

    def enter_initialization_mode(self):
        state_bytes.forget_unreadable()

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._guard(self.unit.setup, start_time)

    def exit_initialization_mode(self):
        self._guard(self.unit.initialize)

    def do_step(self, current_time, step_size):
        state_bytes.forget_unreadable()
        try:
            self.unit.do_step(current_time, step_size)
            return True
        except Exception as err:  # noqa: BLE001
            message = str(err) if isinstance(err, UnitError) else f"{type(err).__name__}: {err}"
            self.log(message, Fmi2Status.error)
            return False  # fmi2Discard from pythonfmu, fmi2Error from the front library

    def terminate(self):
        self._guard(self.unit.terminate)

    # -- FMU state (pythonfmu keeps the returned object alive until the host frees it) -----------------------------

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
        table = {v.name: v for v in self.unit.table}
        for sv in root.find("ModelVariables"):
            v = table[self._name[int(sv.get("valueReference"))]]
            typed = sv[0]
            if v.unit:
                typed.set("unit", v.unit)
            if v.min is not None and v.type in ("Real", "Integer"):
                typed.set("min", repr(v.min) if v.type == "Real" else str(v.min))
            if v.max is not None and v.type in ("Real", "Integer"):
                typed.set("max", repr(v.max) if v.type == "Real" else str(v.max))
        if self._units:
            # FMI 2.0 order: UnitDefinitions right after the CoSimulation element.
            defs = Element("UnitDefinitions")
            for name in sorted(self._units):
                exps, factor = UNITS[name]
                base = {k: str(e) for k, e in exps.items()}
                if factor != 1.0:
                    base["factor"] = repr(factor)
                SubElement(SubElement(defs, "Unit", name=name), "BaseUnit", base)
            root.insert(list(root).index(root.find("CoSimulation")) + 1, defs)
        return root
