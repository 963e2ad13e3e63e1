"""The registry of controllers the ``lookreach brain`` process can run, selected by name.

Extend it in either of two ways:

* add a line to ``BUILTIN`` below (``name -> "module:factory"``; imported only when selected, so a heavy brain does not
  slow down other commands), or
* call :func:`register_controller` from code that runs before :func:`make_controller`.

A factory takes keyword options (from ``--option key=value`` on the command line, plus ``seed`` when the factory
accepts it) and returns an object satisfying :class:`lookreach.interfaces.Controller`. Optional hooks the bus calls
when present (see bridge/README.md): ``set_mode(mode: str)``, ``mode`` (attribute or property),
``save_maps(path: str)``, ``load_maps(path: str)``, ``stalled`` (attribute, property or method: a task that does not
end, in words, or None; the diagnostics warn with it).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable

import numpy as np

from lookreach.interfaces import Command, Controller, Observation, Telemetry

ControllerFactory = Callable[..., Controller]

# name -> "module:callable"; resolved lazily.
BUILTIN: dict[str, str] = {
    "idle": "bridge.controllers:IdleController",
    "dnf": "brain.controller:make_brain",
}

_registered: dict[str, ControllerFactory] = {}


class IdleController:
    """Zero velocity for head and hand, whatever it sees: the safe default, and the bus's trivial controller."""

    modes = ("idle", "learn", "reach")

    def __init__(self) -> None:
        self.mode = "idle"
        self._zero = Command(np.zeros(2), np.zeros(3))

    def reset(self) -> None:
        pass

    def step(self, observation: Observation) -> tuple[Command, Telemetry]:
        return self._zero, Telemetry(time=observation.time)

    def set_mode(self, mode: str) -> None:
        # Accepts every mode name so that experiment scripts can be tried end to end; it stays still in all of them.
        if mode not in self.modes:
            raise ValueError(f"unknown mode {mode!r}; expected one of {self.modes}")
        self.mode = mode


def register_controller(name: str, factory: ControllerFactory, *, replace: bool = False) -> None:
    if not replace and (name in _registered or name in BUILTIN):
        raise ValueError(f"controller {name!r} is already registered")
    _registered[name] = factory


def available_controllers() -> list[str]:
    return sorted(set(BUILTIN) | set(_registered))


def resolve(spec: str) -> Callable:
    """The callable that ``package.module:name`` names (imports the module; ImportError, AttributeError or
    ValueError if it does not resolve)."""
    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise ValueError(f"spec {spec!r} must look like 'package.module:name'")
    return getattr(importlib.import_module(module), attr)


def controller_factory(name: str) -> ControllerFactory:
    """The factory of controller ``name`` (a registered name, or ``module:factory``), without building one."""
    if name in _registered:
        return _registered[name]
    if name in BUILTIN:
        return resolve(BUILTIN[name])
    if ":" in name:
        return resolve(name)
    raise KeyError(f"unknown controller {name!r}; available: {', '.join(available_controllers())}")


def make_controller(name: str, **options) -> Controller:
    """Build the controller ``name`` (a registered name, or ``module:factory``) with keyword ``options``.

    ``seed`` is passed only to factories that accept it, so that ``--seed`` works with every controller.
    """
    factory = controller_factory(name)
    if "seed" in options and not _accepts(factory, "seed"):
        options = {k: v for k, v in options.items() if k != "seed"}
    controller = factory(**options)
    for method in ("reset", "step"):
        if not callable(getattr(controller, method, None)):
            raise TypeError(f"controller {name!r} has no {method}() method")
    return controller


def _accepts(factory: Callable, param: str) -> bool:
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):
        return False
    return param in sig.parameters or any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
