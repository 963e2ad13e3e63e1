"""The brain behind an FMU, independent of the FMI version: variable storage, host steps -> Euler steps, state.

Both units (``fmu.slave2``, ``fmu.slave3``) are thin adapters around :class:`BrainUnit`: they register the variables
of :mod:`fmu.variables` with pythonfmu / pythonfmu3 and forward every FMI call here.

Time: the brain always steps with the fixed internal ``dt``. After a host step ending at ``t + h`` the brain has done
``floor((t + h - t_start) / dt)`` steps in total, so host steps that are not multiples of ``dt`` carry their remainder
over exactly (counting from the start, not by adding up step sizes, so no rounding drifts in); inputs are held over a
host step (zero-order hold), and the outputs are those of the last internal step. A host step shorter than the
remainder to the next internal step runs no step and leaves the outputs as they were.

Errors: a bad call (NaN input, an input or parameter out of its range, a fixed parameter set after initialisation, a
maps file that does not load) raises :class:`UnitError` with a message naming the variable and the value; the rejected
value is not stored (the other values of the same call are). The adapters must not let it reach pythonfmu: pythonfmu 0.7
/ pythonfmu3 0.3 turn any Python exception into ``Fatal`` and release the Python instance on the way (their C++
``handle_py_exception`` decrements the instance's reference count), so the next call into the same instance uses freed
memory and the host process crashes. Instead, the adapters log the message with status Error through the host's logger
and :meth:`BrainUnit.reject` keeps it as pending. A pending error is withdrawn when the host corrects the value (sets
the same variable again, validly, before the step); otherwise the next ``do_step`` does not step and reports it
(``fmi2Error`` through the FMI 2 unit's front library, fmu/status_shim.c, else ``fmi2Discard``, the only non-fatal
failure a pythonfmu 0.7 step can return; ``fmi3Error``). Errors that no value can correct (setting an output, a fixed
parameter after initialisation) always fail the next step. After the failed step the unit goes on with the values it
kept; a host that moves on to the next communication point gets the missed internal steps done by the next step (the
unit counts its steps from the start time). A unit whose initialisation failed refuses every step with the reason."""

from __future__ import annotations

import copy
import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from brain.controller import Brain, BrainConfig
from brain.looking import LookingParams
from brain.maps import MapsError
from fmu import exit_guard, state_bytes
from fmu.variables import LOOKING_PARAMETERS, MODES, Var, build_table, retina_of
from lookreach.interfaces import Observation

#: Where a build with ``--maps`` puts the learned maps inside the FMU's resources folder.
SHIPPED_MAPS = Path("lookreach_maps") / "maps.npz"

# A host time t + h is "at" an internal step if it is within this fraction of dt of it (hosts add up step sizes in
# floating point: 0.1 + 0.2 is not 0.3).
_STEP_TOLERANCE = 1e-6
#: At most this many internal steps in one do_step (1000 s of robot time at dt = 0.01, a few minutes of computing)
MAX_STEPS_PER_CALL = 100_000


# What setting a Real element takes: a plain store, a range check (a bounded input), the checks of a parameter (may it
# be set now, in range?), or a refusal.
_STORE, _BOUNDED, _CHECKED, _NOT_SETTABLE = 0, 1, 2, 3


def _setting(v: Var) -> int:
    """A plain store for an input with no range or one clipped where it is used."""
    if v.causality == "input":
        return _STORE if v.clipped or (v.min is None and v.max is None) else _BOUNDED
    return _CHECKED if v.causality == "parameter" else _NOT_SETTABLE


class UnitError(ValueError):
    """A call the unit refuses; the message tells the host's user what was wrong.

    ``keys`` name what a later valid set withdraws the error with: ``("real", flat index)`` for Real elements,
    ``("value", name)`` for other variables; empty if nothing can (setting an output, a fixed parameter too late).
    """

    def __init__(self, message: str, keys: frozenset = frozenset(), parts: list[tuple[str, frozenset]] | None = None):
        super().__init__(message)
        self.keys = keys
        #: One (message, keys) per rejected variable when one call rejected several.
        self.parts = parts if parts is not None else [(message, keys)]


class BrainUnit:
    def __init__(self, resources: str | os.PathLike | None = None):
        self.resources = Path(resources) if resources else None
        if self.resources is not None:
            exit_guard.install(self.resources)  # pythonfmu's binary would corrupt the host's heap at exit
        self.brain = Brain(BrainConfig())
        self.table: tuple[Var, ...] = build_table(self.brain)
        self.vars = {v.name: v for v in self.table}
        self.retina = retina_of(self.brain.config)

        # Every Real lives in one flat array, so that the adapters get and set many values with one fancy index
        # (the retina alone is 9216 values per step).
        reals = [v for v in self.table if v.type == "Real"]
        self.offset: dict[str, int] = {}
        owner: list[int] = []
        for i, v in enumerate(reals):
            self.offset[v.name] = len(owner)
            owner += [i] * v.size
        self._real_vars = reals
        self._owner = np.array(owner, dtype=np.intp)
        # Per element: what setting it takes (checked with one index per call instead of per variable).
        self._kind = np.array([_setting(reals[i]) for i in owner], dtype=np.int8)
        self._lo = np.array([-math.inf if reals[i].min is None else reals[i].min for i in owner])
        self._hi = np.array([math.inf if reals[i].max is None else reals[i].max for i in owner])
        self.reals = np.zeros(len(owner))
        self.real = {v.name: self.reals[self.offset[v.name] : self.offset[v.name] + v.size] for v in reals}
        self.other: dict[str, int | bool | str] = {}
        for v in self.table:
            if v.type == "Real":
                self.real[v.name][:] = v.start if v.start is not None else 0.0
            else:
                self.other[v.name] = (
                    v.start if v.start is not None else {"Integer": 0, "Boolean": False, "String": ""}[v.type]
                )
        self._outputs = [(n, self.real[f"nodes.{n}"]) for n in self._names("nodes.")]
        self._gates = [(n, self.real[f"gates.{n}"]) for n in self._names("gates.")]
        self._peaks = [(n, self.real[f"peaks.{n}"]) for n in self._names("peaks.")]
        self._counters = self._names("counters.")

        self.initialized = False
        self.init_error: str | None = None
        # Rejected calls not yet reported by a step: (message, keys that withdraw it), see the module docstring.
        self.pending: list[tuple[str, frozenset]] = []
        self.t_start = 0.0
        self.steps = 0
        self._task: tuple[int, float | None] | None = None
        self.intrinsics = None

    def _names(self, prefix: str) -> list[str]:
        return [v.name[len(prefix) :] for v in self.table if v.name.startswith(prefix)]

    # -- values ----------------------------------------------------------------------------------------------------

    def element_name(self, flat: int) -> str:
        v = self._real_vars[self._owner[flat]]
        return v.element_names()[flat - self.offset[v.name]]

    def set_reals(self, flat: np.ndarray, values: np.ndarray) -> None:
        """Set Reals by flat index. Bad values (not finite, out of range, not settable) are rejected - they keep their
        previous value - and raise UnitError after the good ones are stored."""
        flat = np.asarray(flat, dtype=np.intp)
        values = np.asarray(values, dtype=float)
        if flat.size == 0:
            return
        if np.any((flat < 0) | (flat >= self.reals.size)):
            raise UnitError("set: unknown Real value reference")
        ok = np.isfinite(values)
        errors: list[tuple[str, frozenset]] = []
        if not ok.all():
            bad = np.flatnonzero(~ok)
            k = int(bad[0])
            more = f" (and {bad.size - 1} more non-finite values in this call)" if bad.size > 1 else ""
            errors.append(
                (
                    f"{self.element_name(int(flat[k]))} = {values[k]} rejected: not a finite number{more}; "
                    "it keeps its previous value",
                    frozenset(("real", int(f)) for f in flat[bad]),
                )
            )
        kind = self._kind[flat]
        special = np.flatnonzero((kind != _STORE) & ok)
        if special.size:
            # Parameters and outputs: may they be set now? (inputs always may)
            asked = special[kind[special] != _BOUNDED]
            if asked.size:
                owners = self._owner[flat[asked]]
                for i in np.unique(owners):
                    try:
                        self._check_settable(self._real_vars[i])
                    except UnitError as err:  # no value can correct this one
                        ok[asked[owners == i]] = False
                        errors.append((str(err), frozenset()))
                special = special[ok[special]]
            # Within range? Element by element: the others of the call are stored.
            f, x = flat[special], values[special]
            outside = (x < self._lo[f]) | (x > self._hi[f])
            if outside.any():
                bad = special[outside]
                ok[bad] = False
                owners = self._owner[flat[bad]]
                for i in np.unique(owners):
                    mine = bad[owners == i]
                    errors.append(
                        (self._range_message(flat[mine], values[mine]), frozenset(("real", int(f)) for f in flat[mine]))
                    )
        good = flat[ok]
        self.reals[good] = values[ok]
        if self.pending:
            self._withdraw({("real", int(f)) for f in good})
        if errors:
            raise UnitError("; ".join(m for m, _ in errors), parts=errors)

    def get_reals(self, flat: np.ndarray) -> np.ndarray:
        return self.reals[np.asarray(flat, dtype=np.intp)]

    def set_value(self, name: str, value: int | bool | str) -> None:
        """Set an Integer, Boolean or String variable."""
        v = self.vars[name]
        self._check_settable(v)
        if v.type == "Integer":
            value = int(value)
            if (v.min is not None and value < v.min) or (v.max is not None and value > v.max):
                allowed = f">= {v.min}" if v.max is None else f"<= {v.max}" if v.min is None else f"{v.min}..{v.max}"
                raise UnitError(
                    f"{name} = {value} rejected: allowed {allowed} ({v.description}); it keeps "
                    f"its previous value {self.other[name]}",
                    frozenset({("value", name)}),
                )
        elif v.type == "Boolean":
            value = bool(value)
        else:
            value = str(value)
        self.other[name] = value
        if self.pending:
            self._withdraw({("value", name)})

    def set_values(self, names, values) -> None:
        """Set several Integer, Boolean or String variables; a bad one is rejected, the others are set."""
        parts: list[tuple[str, frozenset]] = []
        for name, value in zip(names, values, strict=True):
            try:
                self.set_value(name, value)
            except UnitError as err:
                parts += err.parts
        if parts:
            raise UnitError("; ".join(m for m, _ in parts), parts=parts)

    def get_value(self, name: str) -> int | bool | str:
        return self.other[name]

    def _check_settable(self, v: Var) -> None:
        if v.causality not in ("input", "parameter"):
            raise UnitError(f"{v.name} is an {v.causality} variable and cannot be set")
        if v.causality == "parameter" and v.variability == "fixed" and self.initialized:
            raise UnitError(f"{v.name} is a fixed parameter: it can only be set before initialisation ends")

    def _range_message(self, flat: np.ndarray, values: np.ndarray) -> str:
        lo, hi = float(self._lo[flat[0]]), float(self._hi[flat[0]])
        name = self._real_vars[self._owner[flat[0]]].name
        more = f" (and {flat.size - 1} more values of {name} out of range in this call)" if flat.size > 1 else ""
        return (
            f"{self.element_name(int(flat[0]))} = {float(values[0])} rejected: must be within [{lo}, {hi}]; "
            f"it keeps its previous value {float(self.reals[flat[0]])}{more}"
        )

    # -- life cycle ------------------------------------------------------------------------------------------------

    def setup(self, start_time: float) -> None:
        if not math.isfinite(start_time):
            raise UnitError(f"start time {start_time} is not finite")
        self.t_start = float(start_time)
        self.real["time"][0] = self.t_start

    def config(self) -> BrainConfig:
        looking = replace(LookingParams(), **{n: float(self.real[f"looking.{n}"][0]) for n in LOOKING_PARAMETERS})
        return BrainConfig(
            dt=float(self.real["dt"][0]),
            seed=int(self.other["seed"]),
            looking=looking,
            learn_grid=float(self.real["learn_grid"][0]),
            latency=int(self.other["latency"]),
        )

    def maps_file(self) -> Path | None:
        """The maps to load: ``maps_path`` if set, else the shipped ones if the FMU has some."""
        path = str(self.other["maps_path"])
        if path:
            return Path(path)
        if self.resources is not None and (self.resources / SHIPPED_MAPS).is_file():
            return self.resources / SHIPPED_MAPS
        return None

    def reject(self, err: Exception) -> str:
        """Keep a refused call's reason for the next do_step, unless a valid set of the rejected values withdraws it
        first (see the module docstring); returns the message to log. Any exception counts (a TypeError from an
        adapter is a refused call too)."""
        if isinstance(err, UnitError):
            self.pending += err.parts
            return str(err)
        message = f"{type(err).__name__}: {err}"
        self.pending.append((message, frozenset()))
        return message

    def _withdraw(self, corrected: set) -> None:
        """Drop the pending errors whose every rejected value has been set validly since."""
        kept = []
        for message, keys in self.pending:
            left = keys - corrected
            if not keys or left:
                kept.append((message, left))
        self.pending = kept

    def initialize(self) -> None:
        """End of initialisation: (re)build the brain for the parameters, load maps, take the task."""
        try:
            self._initialize()
        except UnitError as err:
            self.init_error = str(err)
            raise
        except Exception as err:  # anything else is as much a failed initialisation, and must be named as one
            self.init_error = f"{type(err).__name__}: {err}"
            raise UnitError(self.init_error) from None

    def _initialize(self) -> None:
        if int(self.other["seed"]) < 0:
            raise UnitError(f"seed = {self.other['seed']} rejected: must be >= 0")
        cfg = self.config()
        if cfg != self.brain.config:
            try:
                self.brain = Brain(cfg)
            except ValueError as err:
                raise UnitError(f"invalid parameters: {err}") from None
        maps = self.maps_file()
        if maps is not None:
            try:
                self.brain.load_maps(maps)
            except MapsError as err:
                raise UnitError(f"maps_path: {err}") from None
        self._check_save_path()
        self.intrinsics = self.retina.intrinsics(float(self.real["camera_hfov"][0]))
        self.initialized = True
        self._apply_task()

    def _check_save_path(self) -> None:
        """A ``maps_save_path`` that cannot be written is refused now, not at terminate after the whole run (when
        what was learned would be lost)."""
        path = str(self.other["maps_save_path"])
        if not path:
            return
        target = Path(path)
        if target.is_dir():
            raise UnitError(f"maps_save_path: {path} is a folder, not a file")
        folder = target.parent.resolve()
        while not folder.exists():  # missing folders are made when the maps are saved: the nearest one there counts
            folder = folder.parent
        if not folder.is_dir():
            raise UnitError(f"maps_save_path: {path}: {folder} is a file, not a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise UnitError(f"maps_save_path: {path}: cannot write into {folder}")

    def _apply_task(self) -> None:
        cue = float(self.real["cue_hue"][0]) if self.other["use_cue"] else None
        task = (int(self.other["mode"]), cue)
        if task != self._task:
            self.brain.set_mode(MODES[task[0]], cue_hue=cue)
            self._task = task

    def image(self) -> np.ndarray:
        """The retina input as the HxWx3 uint8 image the brain takes (the inverse of value / 255)."""
        rgb = np.rint(np.clip(self.real["retina"], 0.0, 1.0) * 255.0).astype(np.uint8)
        return rgb.reshape(self.retina.shape)

    def do_step(self, t: float, h: float) -> None:
        """Advance to ``t + h``; raises UnitError (and does not step) after a rejected call or a failed init."""
        if self.pending:
            messages = "; ".join(dict.fromkeys(m for m, _ in self.pending))  # once each (hosts may set twice)
            self.pending = []
            raise UnitError(f"step from t = {t} not done: an earlier call was rejected and not corrected ({messages})")
        if not self.initialized:
            reason = f": {self.init_error}" if self.init_error else " (exit initialisation mode first)"
            raise UnitError(f"the unit is not initialised{reason}")
        if not (math.isfinite(t) and math.isfinite(h) and h >= 0):
            raise UnitError(f"do_step(t={t}, h={h}) rejected: t and the step size must be finite, the step >= 0")
        dt = self.brain.config.dt
        target = math.floor((t + h - self.t_start) / dt + _STEP_TOLERANCE)
        n = target - self.steps
        if n < 0:
            raise UnitError(
                f"do_step(t={t}, h={h}) ends before the unit's time "
                f"{self.t_start + self.steps * dt} (roll back with set FMU state instead)"
            )
        if n > MAX_STEPS_PER_CALL:  # ~2 ms each: a host's 1e6 s step would block it for days
            raise UnitError(
                f"do_step(t={t}, h={h}) would run {n} internal steps of {dt} s, more than {MAX_STEPS_PER_CALL} "
                "in one call: step in smaller parts"
            )
        self._apply_task()
        self.real["time"][0] = t + h
        if n == 0:
            return
        image = self.image()
        head_q, arm_q, hand = self.real["head_q"].copy(), self.real["arm_q"].copy(), self.real["hand_pos"].copy()
        for _ in range(n):
            obs = Observation(
                time=self.t_start + self.steps * dt,
                image=image,
                intrinsics=self.intrinsics,
                head_q=head_q,
                arm_q=arm_q,
                hand_pos=hand,
            )
            cmd, tel = self.brain.step(obs)
            self.steps += 1
        self._write_outputs(cmd, tel)

    def _write_outputs(self, cmd, tel) -> None:
        self.real["head_velocity"][:] = cmd.head_velocity
        self.real["hand_velocity"][:] = cmd.hand_velocity
        self.other["steps"] = self.steps
        for name, out in self._outputs:
            out[0] = tel.nodes.get(name, 0.0)
        for name, out in self._gates:
            out[0] = tel.gates.get(name, 0.0)
        for name, out in self._peaks:
            p = np.asarray(tel.peaks.get(name, ()), dtype=float)
            valid = p.shape == out.shape and bool(np.all(np.isfinite(p)))
            out[:] = p if valid else 0.0
            self.other[f"peak_valid.{name}"] = valid
        for name in self._counters:
            self.other[f"counters.{name}"] = int(tel.counters.get(name, 0))

    def terminate(self) -> None:
        path = str(self.other["maps_save_path"])
        if path and self.initialized:
            try:
                self.brain.save_maps(path)
            except (MapsError, OSError) as err:
                raise UnitError(f"maps_save_path: {err}") from None

    # -- FMU state -------------------------------------------------------------------------------------------------

    def get_state(self) -> dict:
        """Everything a rollback needs: the brain (fields, nodes, noise generator, maps), variables and time."""
        return {
            "brain": self.brain.snapshot(),
            "reals": self.reals.copy(),
            "other": dict(self.other),
            "steps": self.steps,
            "t_start": self.t_start,
            "initialized": self.initialized,
            "task": self._task,
            "config": self.brain.config,
        }

    def set_state(self, state: dict) -> None:
        """Back to ``state`` (from :meth:`get_state`, or deserialised by :mod:`fmu.state_bytes`). A state that does
        not restore - unreadable bytes, a dict of something else, one that fails half way - is refused, and the unit
        keeps everything it had (it is put back from a copy taken first)."""
        if isinstance(state, state_bytes.Unreadable):
            raise UnitError(f"set FMU state: {state.reason}; the unit keeps its state")
        if not isinstance(state, dict) or "brain" not in state:
            raise UnitError("set FMU state: not a state of this unit; the unit keeps its state")
        backup, pending = self.get_state(), self.pending
        try:
            self._set_state(state)
        except Exception as err:  # noqa: BLE001 - whatever broke, the state set must not be half of one
            reason = f"{type(err).__name__}: {err}"
            try:
                self._set_state(backup)
            except Exception as again:  # noqa: BLE001 - reported, never raised past the adapters
                raise UnitError(
                    f"set FMU state: it does not restore ({reason}), and the unit's own state could not be put "
                    f"back ({type(again).__name__}: {again}); reset or instantiate the unit again"
                ) from err
            self.pending = pending
            raise UnitError(f"set FMU state: it does not restore ({reason}); the unit keeps its state") from err

    def _set_state(self, state: dict) -> None:
        self.pending = []  # a rollback replaces everything since the state was taken
        if state["config"] != self.brain.config:
            # A state taken before initialisation rebuilt the brain with other parameters.
            self.brain = Brain(state["config"])
        # Deep copies: the host may set the same state again later.
        self.brain.restore(copy.deepcopy(state["brain"]))
        self.reals[:] = state["reals"]
        self.other = dict(state["other"])
        self.steps, self.t_start, self.initialized = state["steps"], state["t_start"], state["initialized"]
        self._task = state["task"]
        if self.initialized:
            self.intrinsics = self.retina.intrinsics(float(self.real["camera_hfov"][0]))
