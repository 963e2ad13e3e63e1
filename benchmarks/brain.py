"""Speed of the brain's architecture: one step of the looking system at its default resolution."""

from __future__ import annotations

import dataclasses

from benchmarks.timing import Figure, figure_ms
from brain.controller import Brain, BrainConfig
from brain.dnf import Architecture, Field, Simulator
from brain.looking import LookingParams, LookingSystem, add_looking


def _observation():
    from body import Body, BodyConfig, load_scene

    return Body(BodyConfig(), scene=load_scene("three")).reset()


def _fft_everywhere_step(obs):
    """Baseline: the same network with every field convolved by FFT (the usual choice of DNF simulators)."""
    arch = Architecture()
    add_looking(arch, LookingParams())
    for name, el in list(arch.elements.items()):
        if isinstance(el, Field) and el.kernel is not None:
            arch.elements[name] = dataclasses.replace(el, convolution="fft")
    sim = Simulator(arch.build(dt=0.01), seed=0)
    looking = LookingSystem(sim, LookingParams())
    looking.set_active(True)

    def step():
        looking.before_step(obs.image, obs.head_q, obs.intrinsics)
        sim.step()
        looking.after_step()

    return step


def run(quick: bool = False) -> dict[str, Figure]:
    n = 100 if quick else 1000
    obs = _observation()
    brain = Brain(BrainConfig(seed=0))
    brain.set_mode("look")
    for _ in range(30):  # past start-up: peaks formed, a saccade under way
        brain.step(obs)
    return {
        "brain.looking.step": figure_ms(
            lambda: brain.step(obs), n, target=1.5,
            baseline=("every field by FFT", _fft_everywhere_step(obs), n // 4),
        )
    }
