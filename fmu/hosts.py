"""Run the FMI 2.0 unit (or, with fmpy, the FMI 3.0 unit) in a co-simulation host on a fixed input schedule.

    python -P fmu/hosts.py {fmpy,fmpy3,libcosim,ecos} UNIT.fmu OUT.json [--steps N] [--step-size H]
    python -P fmu/hosts.py {faults,faults3,faults-libcosim,faults-libcosim-error,faults-ecos} UNIT.fmu OUT.json

Each host gets the same inputs at the same communication points (:func:`inputs_at`: look mode, a slowly moving head,
a grey retina with a red object that jumps halfway through) and records every Real and Integer output after each
step, so the records of different hosts can be compared value by value. ``fmpy`` also accepts ``--steps-file`` with
irregular step sizes.

The script imports none of the project's packages: the unit must bring its own code (``brain``, ``lookreach``,
``fmu`` in its resources) - ``-P`` keeps the script's folder off ``sys.path``, and the record says where the unit's
``brain`` package was loaded from. ecos needs ``libtbb.so.12`` on ``LD_LIBRARY_PATH`` (PyPI ``tbb`` installs it in
``<venv>/lib``).

The ``faults*`` hosts make bad calls (NaN inputs, invalid parameters, ...) and record the status each host reports
for them and for the steps after them (tests/fmu/test_faults.py).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Unit:
    """What a host needs from the model description: value references by name, and the names to record."""

    path: Path
    fmi: int
    guid: str
    vr: dict[str, int]
    sizes: dict[str, int]
    types: dict[str, str]
    retina_shape: tuple[int, ...]
    recorded: tuple[str, ...]

    @staticmethod
    def read(path: str | Path) -> Unit:
        from fmpy import read_model_description

        md = read_model_description(str(path))
        fmi = int(md.fmiVersion[0])
        vr = {v.name: v.valueReference for v in md.modelVariables}
        types = {v.name: v.type for v in md.modelVariables}
        sizes = {
            v.name: int(np.prod([int(d.start) for d in v.dimensions])) if fmi == 3 and v.dimensions else 1
            for v in md.modelVariables
        }
        if fmi == 2:
            last = max((n for n in vr if n.startswith("retina[")), key=lambda n: vr[n])
            shape = tuple(int(x) for x in re.findall(r"\d+", last))
        else:
            var = next(v for v in md.modelVariables if v.name == "retina")
            shape = tuple(int(d.start) for d in var.dimensions)
        recorded = tuple(
            v.name
            for v in md.modelVariables
            if v.causality == "output"
            and v.type in ("Real", "Float64", "Integer", "Int32")
            and not (fmi == 3 and v.dimensions)
        )
        if fmi == 3:
            # Arrays are recorded element-wise under FMI 2.0 names, so that records of both units compare directly.
            recorded += tuple(
                f"{v.name}[{i + 1}]"
                for v in md.modelVariables
                if v.causality == "output" and v.dimensions
                for i in range(int(v.dimensions[0].start))
            )
        guid = md.guid if fmi == 2 else md.instantiationToken
        return Unit(Path(path), fmi, guid, vr, sizes, types, shape, recorded)


def inputs_at(k: int, steps: int, retina_shape: tuple[int, ...]) -> dict[str, np.ndarray | int]:
    """The input schedule at communication point ``k`` (of ``steps``)."""
    rows, cols, _ = retina_shape
    image = np.full(retina_shape, 0.5)  # grey: no colour strength, as the table
    r, c = (rows * 3 // 10, cols * 7 // 10) if k < steps // 2 else (rows * 6 // 10, cols // 5)
    image[r : r + 6, c : c + 6] = (1.0, 0.15, 0.1)
    return {
        "mode": 1,
        "head_q": np.array([0.05 * math.sin(0.1 * k), 0.9 + 0.02 * math.cos(0.07 * k)]),
        "arm_q": np.zeros(7),
        "hand_pos": np.array([0.55, -0.40, 0.10]),
        "retina": image.ravel(),
    }


def _elements(name: str, n: int) -> list[str]:
    return [f"{name}[{i + 1}]" for i in range(n)]


def _scalar_inputs(unit: Unit, inputs: dict) -> tuple[list[str], list[float]]:
    """FMI 2.0 names and values of the Real inputs (retina elements in row-major order)."""
    names: list[str] = []
    values: list[float] = []
    for key in ("head_q", "arm_q", "hand_pos"):
        names += _elements(key, inputs[key].size)
        values += inputs[key].tolist()
    names += [f"retina[{r + 1},{c + 1},{ch + 1}]" for r, c, ch in np.ndindex(*unit.retina_shape)]
    values += inputs["retina"].tolist()
    return names, values


def _changed(named: tuple[list[str], list[float]], last: dict[str, float]) -> tuple[list[str], list[float]]:
    """Only the inputs whose value changed since the last call (a host sets what changed; the retina changes once)."""
    names, values = [], []
    for n, x in zip(*named, strict=True):
        if last.get(n) != x:
            names.append(n)
            values.append(x)
            last[n] = x
    return names, values


def _brain_origin() -> str:
    mod = sys.modules.get("brain")
    return getattr(mod, "__file__", "") or ""


def _guarded_binaries() -> list[str]:
    """The unit binaries whose exit-time fault the unit's fmu.exit_guard defused in this process."""
    guard = sys.modules.get("fmu.exit_guard")  # the unit's copy, imported from its resources (if it was loaded)
    return guard.guarded() if guard is not None else []


# -- hosts ---------------------------------------------------------------------------------------------------------


def run_fmpy(unit: Unit, step_sizes: list[float]) -> list[list[float]]:
    """fmpy's FMU2Slave / FMU3Slave, driven call by call."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    tmp = extract(str(unit.path))
    try:
        cls = FMU2Slave if unit.fmi == 2 else FMU3Slave
        slave = cls(
            guid=unit.guid,
            unzipDirectory=tmp,
            modelIdentifier="LookReachBrain",
            instanceName="brain",
            fmiCallLogger=None,
        )
        if unit.fmi == 2:
            slave.instantiate(loggingOn=True)
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
        else:
            slave.instantiate(loggingOn=True)
            slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
        rows = []
        t = 0.0
        steps = len(step_sizes)
        for k, h in enumerate(step_sizes):
            inputs = inputs_at(k, steps, unit.retina_shape)
            if unit.fmi == 2:
                names, values = _scalar_inputs(unit, inputs)
                slave.setReal([unit.vr[n] for n in names], values)
                slave.setInteger([unit.vr["mode"]], [inputs["mode"]])
            else:
                arrays = ("head_q", "arm_q", "hand_pos", "retina")
                slave.setFloat64([unit.vr[a] for a in arrays], np.concatenate([inputs[a] for a in arrays]).tolist())
                slave.setInt32([unit.vr["mode"]], [inputs["mode"]])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            rows.append(_read_fmpy(unit, slave))
        slave.terminate()
        slave.freeInstance()
    finally:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return rows


def _read_fmpy(unit: Unit, slave) -> list[float]:
    row = []
    for name in unit.recorded:
        if unit.fmi == 2:
            if unit.types[name] == "Integer":
                row.append(float(slave.getInteger([unit.vr[name]])[0]))
            else:
                row.append(slave.getReal([unit.vr[name]])[0])
        else:
            base, _, idx = name.partition("[")
            if idx:
                values = slave.getFloat64([unit.vr[base]], nValues=unit.sizes[base])
                row.append(values[int(idx[:-1]) - 1])
            elif unit.types[name] == "Int32":
                row.append(float(slave.getInt32([unit.vr[name]])[0]))
            else:
                row.append(slave.getFloat64([unit.vr[name]])[0])
    return row


def run_libcosim(unit: Unit, step_sizes: list[float]) -> list[list[float]]:
    """libcosim (Open Simulation Platform) through libcosimpy: fixed step in nanoseconds, inputs by an override
    manipulator, outputs by a last-value observer."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    if len(set(step_sizes)) != 1:
        raise SystemExit("libcosim: fixed step sizes only")
    log_output_level(CosimLogLevel.WARNING)
    step_ns = round(step_sizes[0] * 1e9)
    execution = CosimExecution.from_step_size(step_size=step_ns)
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(unit.path), instance_name="brain"))
    manipulator = CosimManipulator.create_override()
    observer = CosimObserver.create_last_value()
    execution.add_manipulator(manipulator=manipulator)
    execution.add_observer(observer=observer)
    ints = [n for n in unit.recorded if unit.types[n] == "Integer"]
    reals = [n for n in unit.recorded if unit.types[n] != "Integer"]
    rows = []
    steps = len(step_sizes)
    last: dict[str, float] = {}
    for k in range(steps):
        inputs = inputs_at(k, steps, unit.retina_shape)
        names, values = _changed(_scalar_inputs(unit, inputs), last)
        if names and not manipulator.slave_real_values(index, [unit.vr[n] for n in names], values):
            raise RuntimeError("libcosim: setting the inputs failed")
        manipulator.slave_integer_values(index, [unit.vr["mode"]], [inputs["mode"]])
        if not execution.step():
            raise RuntimeError(f"libcosim: step {k} failed")
        got = dict(zip(reals, observer.last_real_values(index, [unit.vr[n] for n in reals]), strict=True))
        got.update(zip(ints, map(float, observer.last_integer_values(index, [unit.vr[n] for n in ints])), strict=True))
        rows.append([got[n] for n in unit.recorded])
    del CosimVariableType  # imported to fail early if libcosimpy's layout changes
    execution.stop()
    return rows


def run_ecos(unit: Unit, step_sizes: list[float]) -> list[list[float]]:
    """ecos through ecospy: fixed step in seconds, variables addressed as ``instance::name``."""
    from ecospy import EcosSimulation, EcosSimulationStructure

    if len(set(step_sizes)) != 1:
        raise SystemExit("ecos: fixed step sizes only")
    structure = EcosSimulationStructure()
    structure.add_model("brain", str(unit.path))
    rows = []
    steps = len(step_sizes)
    with EcosSimulation(structure=structure, step_size=step_sizes[0]) as sim:
        sim.init()
        last: dict[str, float] = {}
        for k in range(steps):
            inputs = inputs_at(k, steps, unit.retina_shape)
            names, values = _changed(_scalar_inputs(unit, inputs), last)
            for n, x in zip(names, values, strict=True):
                sim.set_real(f"brain::{n}", x)
            sim.set_integer("brain::mode", inputs["mode"])
            sim.step()
            rows.append(
                [
                    float(sim.get_integer(f"brain::{n}")) if unit.types[n] == "Integer" else sim.get_real(f"brain::{n}")
                    for n in unit.recorded
                ]
            )
        sim.terminate()
    return rows


def _recorder(calls: list[tuple[str, str]]):
    """``attempt(what, fn, *args)``: call fn and append (what, "ok") or (what, "<exception>") to ``calls``."""

    def attempt(what: str, fn, *args) -> None:
        try:
            fn(*args)
            calls.append((what, "ok"))
        except Exception as err:  # noqa: BLE001 - recorded for the test to judge
            calls.append((what, f"{type(err).__name__}: {err}"))

    return attempt


def run_faults(unit: Unit) -> dict:
    """Bad calls in fmpy (FMI 2.0): invalid parameters, a maps file that does not exist, NaN and out-of-range
    inputs, setting an output or a fixed parameter after initialisation. Each call is followed by a step, and the
    status of both is recorded; fmpy's default logger prints the unit's messages to stdout."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    calls: list[tuple[str, str]] = []
    attempt = _recorder(calls)

    tmp = extract(str(unit.path))
    vr = unit.vr
    try:
        # An instance whose initialisation fails: it refuses to step, the process goes on.
        bad = FMU2Slave(guid=unit.guid, unzipDirectory=tmp, modelIdentifier="LookReachBrain", instanceName="bad")
        bad.instantiate(loggingOn=True)
        bad.setupExperiment(startTime=0.0)
        bad.enterInitializationMode()
        attempt("set maps_path", bad.setString, [vr["maps_path"]], ["/nonexistent/maps.npz"])
        attempt("exit init with missing maps", bad.exitInitializationMode)
        attempt("step after failed init", bad.doStep, 0.0, 0.01)
        attempt("step again after failed init", bad.doStep, 0.0, 0.01)
        bad.terminate()
        bad.freeInstance()

        good = FMU2Slave(guid=unit.guid, unzipDirectory=tmp, modelIdentifier="LookReachBrain", instanceName="good")
        good.instantiate(loggingOn=True)
        good.setupExperiment(startTime=0.0)
        good.enterInitializationMode()
        attempt("set dt=-1", good.setReal, [vr["dt"]], [-1.0])
        attempt("set dt=nan", good.setReal, [vr["dt"]], [math.nan])
        good.exitInitializationMode()
        attempt("step after bad parameters", good.doStep, 0.0, 0.01)
        bad_calls = {
            3: ("set head_q[1]=nan", good.setReal, [vr["head_q[1]"]], [math.nan]),
            6: ("set retina[1,1,1]=inf", good.setReal, [vr["retina[1,1,1]"]], [math.inf]),
            9: ("set mode=99", good.setInteger, [vr["mode"]], [99]),
            12: ("set output head_velocity[1]", good.setReal, [vr["head_velocity[1]"]], [1.0]),
            15: ("set fixed parameter dt after init", good.setReal, [vr["dt"]], [0.02]),
            18: (
                "set head_q[1]=nan, head_q[2]=0.5 in one call",
                good.setReal,
                [vr["head_q[1]"], vr["head_q[2]"]],
                [math.nan, 0.5],
            ),
            27: ("set hand_pos[1]=1e300", good.setReal, [vr["hand_pos[1]"]], [1e300]),
        }
        # A bad value the host corrects before the step: the step runs.
        corrected = {
            21: ("set head_q[1]=nan", good.setReal, [vr["head_q[1]"]], [math.nan]),
            24: ("set mode=-1", good.setInteger, [vr["mode"]], [-1]),
        }
        t = 0.0
        for k in range(30):
            inputs = inputs_at(k, 30, unit.retina_shape)
            names, values = _scalar_inputs(unit, inputs)
            if k in corrected:
                what, fn, *args = corrected[k]
                attempt(f"{what} (corrected)", fn, *args)
            good.setReal([vr[n] for n in names], values)
            good.setInteger([vr["mode"]], [inputs["mode"]])
            if k in bad_calls:
                what, fn, *args = bad_calls[k]
                attempt(what, fn, *args)
                if k == 18:
                    calls.append(("head_q[2] after the partly bad call", repr(good.getReal([vr["head_q[2]"]])[0])))
                attempt(f"step after {what}", good.doStep, t, 0.01)  # refused: nothing is stepped
            attempt(f"doStep {k}", good.doStep, t, 0.01)
            t += 0.01
        outputs = good.getReal([vr[n] for n in unit.recorded if unit.types[n] == "Real"])
        record = {
            "calls": calls,
            "outputs_finite": bool(np.all(np.isfinite(outputs))),
            "steps": int(good.getInteger([vr["steps"]])[0]),
            "dt": good.getReal([vr["dt"]])[0],
            "mode": int(good.getInteger([vr["mode"]])[0]),
            "head_q1": good.getReal([vr["head_q[1]"]])[0],
        }
        good.terminate()
        good.freeInstance()
    finally:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return record


def run_faults3(unit: Unit) -> dict:
    """Bad calls in fmpy (FMI 3.0): an invalid parameter, a NaN element of an array input, an out-of-range mode;
    each followed by a step (fmi3Error), then the same bad input corrected before the step."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    calls: list[tuple[str, str]] = []
    attempt = _recorder(calls)

    tmp = extract(str(unit.path))
    vr = unit.vr
    arrays = ("head_q", "arm_q", "hand_pos", "retina")
    try:
        s = FMU3Slave(guid=unit.guid, unzipDirectory=tmp, modelIdentifier="LookReachBrain", instanceName="brain")
        s.instantiate(loggingOn=True)
        s.enterInitializationMode(startTime=0.0)
        attempt("set dt=-1", s.setFloat64, [vr["dt"]], [-1.0])
        s.exitInitializationMode()
        attempt("step after bad parameters", s.doStep, 0.0, 0.01)
        t = 0.0
        for k in range(12):
            inputs = inputs_at(k, 12, unit.retina_shape)
            good = np.concatenate([inputs[a] for a in arrays])
            bad = good.copy()
            bad[0] = math.nan  # head_q[1]
            if k == 6:
                attempt("set head_q[1]=nan (corrected)", s.setFloat64, [vr[a] for a in arrays], bad.tolist())
            s.setFloat64([vr[a] for a in arrays], good.tolist())
            s.setInt32([vr["mode"]], [inputs["mode"]])
            if k == 3:
                attempt("set head_q[1]=nan", s.setFloat64, [vr[a] for a in arrays], bad.tolist())
                attempt("step after set head_q[1]=nan", s.doStep, t, 0.01)
            if k == 9:
                attempt("set mode=99", s.setInt32, [vr["mode"]], [99])
                attempt("step after set mode=99", s.doStep, t, 0.01)
            attempt(f"doStep {k}", s.doStep, t, 0.01)
            t += 0.01
        record = {
            "calls": calls,
            "steps": int(s.getInt32([vr["steps"]])[0]),
            "dt": s.getFloat64([vr["dt"]])[0],
            "mode": int(s.getInt32([vr["mode"]])[0]),
            "head_q1": s.getFloat64([vr["head_q"]], nValues=2)[0],
        }
        s.terminate()
        s.freeInstance()
    finally:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return record


class _LibcosimFaults:
    """One libcosim execution of the unit with an override manipulator and a last-value observer; ``step(what)``
    records whether ``execution.step()`` succeeded and the unit's ``steps`` output."""

    def __init__(self, unit: Unit, initial: dict[str, float]):
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimManipulator import CosimManipulator
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave

        log_output_level(CosimLogLevel.WARNING)
        self.vr = unit.vr
        self.execution = CosimExecution.from_step_size(step_size=10_000_000)
        self.index = self.execution.add_local_slave(CosimLocalSlave(fmu_path=str(unit.path), instance_name="brain"))
        self.manipulator = CosimManipulator.create_override()
        self.observer = CosimObserver.create_last_value()
        self.execution.add_manipulator(manipulator=self.manipulator)
        self.execution.add_observer(observer=self.observer)
        for name, value in initial.items():
            if unit.types[name] == "Integer":
                self.execution.integer_initial_value(self.index, self.vr[name], int(value))
            else:
                self.execution.real_initial_value(self.index, self.vr[name], float(value))
        self.calls: list[tuple[str, str]] = []

    def step(self, what: str) -> None:
        ok = self.execution.step()
        steps = self.observer.last_integer_values(self.index, [self.vr["steps"]])[0]
        self.calls.append((what, f"{'ok' if ok else 'failed'}, steps={steps}"))

    def set_real(self, name: str, value: float) -> None:
        self.manipulator.slave_real_values(self.index, [self.vr[name]], [value])

    def set_integer(self, name: str, value: int) -> None:
        self.manipulator.slave_integer_values(self.index, [self.vr[name]], [value])

    def real(self, name: str) -> float:
        return self.observer.last_real_values(self.index, [self.vr[name]])[0]


def run_faults_libcosim(unit: Unit) -> dict:
    """A NaN input and an invalid parameter in libcosim: what ``execution.step()`` says, then the same input
    corrected. libcosim's override manipulator sets its value before every step until it is changed."""
    run = _LibcosimFaults(unit, {"dt": -1.0, "mode": 1})
    run.step("step after bad parameter dt=-1")
    run.step("step 1")
    run.set_real("head_q[1]", math.nan)
    run.step("step with head_q[1]=nan")
    run.step("step with head_q[1]=nan again")
    run.set_real("head_q[1]", 0.2)
    run.step("step with head_q[1]=0.2")
    run.set_integer("mode", 99)
    run.step("step with mode=99")
    run.set_integer("mode", 1)
    run.step("step with mode=1")
    record = {"calls": run.calls, "head_q1": run.real("head_q[1]"), "dt": run.real("dt")}
    run.execution.stop()
    return record


def run_faults_libcosim_error(unit: Unit) -> dict:
    """A NaN input in libcosim with the default unit (fmi2Error): libcosim fails the step and, as it does after any
    model error, steps that execution no more; the process goes on."""
    run = _LibcosimFaults(unit, {"mode": 1})
    run.step("step 1")
    run.set_real("head_q[1]", math.nan)
    run.step("step with head_q[1]=nan")
    run.set_real("head_q[1]", 0.2)
    run.step("step with head_q[1]=0.2")
    record = {"calls": run.calls, "head_q1": run.real("head_q[1]")}
    run.execution.stop()
    return record


def run_faults_ecos(unit: Unit) -> dict:
    """A NaN input and an out-of-range mode in ecos: what ``sim.step()`` says and whether the unit stepped."""
    from ecospy import EcosSimulation, EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("brain", str(unit.path))
    calls: list[tuple[str, str]] = []
    with EcosSimulation(structure=structure, step_size=0.01) as sim:
        sim.init()
        sim.set_integer("brain::mode", 1)

        def step(what: str) -> None:
            try:
                t = sim.step()
                calls.append((what, f"ok, t={t:.2f}, steps={sim.get_integer('brain::steps')}"))
            except Exception as err:  # noqa: BLE001 - recorded for the test to judge
                calls.append((what, f"{type(err).__name__}: {err}"))

        step("step 0")
        sim.set_real("brain::head_q[1]", math.nan)
        step("step with head_q[1]=nan")
        sim.set_real("brain::head_q[1]", 0.2)
        step("step with head_q[1]=0.2")
        sim.set_integer("brain::mode", 99)
        step("step with mode=99")
        step("step after mode=99")
        record = {"calls": calls, "head_q1": sim.get_real("brain::head_q[1]"), "mode": sim.get_integer("brain::mode")}
        sim.terminate()
    return record


FAULTS = {
    "faults": run_faults,
    "faults3": run_faults3,
    "faults-libcosim": run_faults_libcosim,
    "faults-libcosim-error": run_faults_libcosim_error,
    "faults-ecos": run_faults_ecos,
}
HOSTS = {"fmpy": run_fmpy, "fmpy3": run_fmpy, "libcosim": run_libcosim, "ecos": run_ecos, **FAULTS}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("host", choices=sorted(HOSTS))
    p.add_argument("fmu")
    p.add_argument("out")
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--step-size", type=float, default=0.01)
    p.add_argument("--steps-file", help="JSON list of step sizes (fmpy only)")
    args = p.parse_args(argv)
    unit = Unit.read(args.fmu)
    if args.steps_file:
        step_sizes = [float(x) for x in json.loads(Path(args.steps_file).read_text())]
    else:
        step_sizes = [args.step_size] * args.steps
    if args.host in FAULTS:
        record = FAULTS[args.host](unit)
    else:
        rows = HOSTS[args.host](unit, step_sizes)
        record = {"names": list(unit.recorded), "times": np.cumsum(step_sizes).tolist(), "rows": rows}
    record.update(host=args.host, fmi=unit.fmi, brain_from=_brain_origin(), guarded=_guarded_binaries())
    Path(args.out).write_text(json.dumps(record))
    return 0


if __name__ == "__main__":
    sys.exit(main())
