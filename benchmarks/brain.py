"""Speed of the brain's architecture at its default resolution: one step in look mode (``brain.looking.step``) and one
step of the whole architecture in learn mode (``brain.step``: looking, organisation, gaze / hand / hand-target fields,
the arm, and the 4-D gaze -> hand map's read-out; Eq. (2) itself runs only in the short learning windows, on the
block where both peaks are)."""

from __future__ import annotations

import dataclasses

from benchmarks.timing import Figure, figure_ms
from brain.controller import Brain, BrainConfig
from brain.dnf import Architecture, Field, Simulator
from brain.looking import LookingParams, LookingSystem, add_looking
from lookreach.runtime import limit_threads


def _observation():
    from body import Body, BodyConfig, load_scene

    return Body(BodyConfig(), scene=load_scene("three")).reset()


def _looking_step(obs, convolution: str | None = None):
    """One step of the looking system alone (its fields, nodes and between-step transforms), as the Brain runs it;
    ``convolution`` forces every field's backend (the baseline: FFT everywhere, the usual choice of DNF simulators)."""
    arch = Architecture()
    add_looking(arch, LookingParams())
    if convolution:
        for name, el in list(arch.elements.items()):
            if isinstance(el, Field) and el.kernel is not None:
                arch.elements[name] = dataclasses.replace(el, convolution=convolution)
    sim = Simulator(arch.build(dt=0.01), seed=0)
    looking = LookingSystem(sim, LookingParams())
    looking.set_active(True)

    def step():
        looking.before_step(obs.image, obs.head_q, obs.intrinsics)
        sim.step()
        looking.after_step()

    for _ in range(30):  # past start-up: peaks formed, a saccade under way
        step()
    return step


def run(quick: bool = False) -> dict[str, Figure]:
    n = 100 if quick else 1000
    obs = _observation()
    limit_threads()  # as the Brain runs: libraries loaded since start-up included
    figures = {
        "brain.looking.step": figure_ms(
            _looking_step(obs),
            n,
            target=1.5,
            baseline=("every field by FFT", _looking_step(obs, "fft"), n // 4),
        )
    }
    brain = Brain(BrainConfig(seed=0))
    brain.set_mode("look")
    for _ in range(30):  # past start-up: peaks formed, a saccade under way
        brain.step(obs)
    whole = Brain(BrainConfig(seed=0))
    whole.set_mode("learn")
    for _ in range(30):
        whole.step(obs)
    figures["brain.step"] = figure_ms(
        lambda: whole.step(obs),
        n,
        target=2.0,
        baseline=("look mode (no reaching load)", lambda: brain.step(obs), n // 4),
    )
    return figures
