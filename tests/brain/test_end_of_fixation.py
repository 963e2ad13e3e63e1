"""The end of fixation (eof) resets the target memory also when the target field stayed on through the fixation.

eof's pulse is short: it switches off its own input (sbg_done). A target field still on at that moment kept feeding
the memory, which outlived the pulse and re-triggered a saccade to the stale offset (seen in a learn-look run: the
tilt gain halved in that one cycle). eof therefore holds itself while the memory still has a peak
(``LookingParams.eof_hold``).
"""

from __future__ import annotations

import dataclasses

from brain.dnf import Architecture, ExternalInput, GaussInput, Simulator
from brain.looking import LookingParams, add_looking


def _after_end_of_fixation(hold: float) -> tuple[list[float], list[float], list[float]]:
    """Drive the target field (as a percept would) until eof fires after a finished saccade; return eof's output and
    the maxima of the target memory's and the target field's activation for the 0.8 s after eof came on."""
    p = dataclasses.replace(LookingParams(), eof_hold=hold)
    arch = Architecture()
    add_looking(arch, p)
    X, Y, _ = p.retina.shape
    arch.add(GaussInput("drive", (X, Y), amplitude=8.0, center=(40.0, 30.0), sigma=2.0))
    arch.connect("drive", "target", 1.0)
    arch.add(ExternalInput("burst_over", ()))
    arch.connect("burst_over", "sbg_done", 1.0)
    sim = Simulator(arch.build(dt=0.01), seed=0)
    for _ in range(100):  # the target field and the memory hold the target
        sim.step()
    assert sim.activation("target").max() > 0 and sim.activation("target_memory").max() > 0
    sim.set_input("burst_over", 12.0)  # the saccade ends: sbg_done switches on, eof follows
    for _ in range(5):
        sim.step()
    sim.set_input("burst_over", 0.0)
    eof, memory, target = [], [], []
    for _ in range(200):
        sim.step()
        if sim.node("eof") > 0.5 or eof:
            sim.set_gauss("drive", amplitude=0.0)  # the target field is inhibited from here on, the input gone
            eof.append(sim.node("eof"))
            memory.append(float(sim.activation("target_memory").max()))
            target.append(float(sim.activation("target").max()))
            if len(eof) == 80:
                break
    assert eof, "eof never came on"
    return eof, memory, target


def test_eof_holds_until_the_memory_is_gone():
    eof, memory, target = _after_end_of_fixation(LookingParams().eof_hold)
    off = next(i for i, f in enumerate(eof) if f < 0.5)  # eof's release
    assert memory[off] < 0.0  # nothing left to re-trigger a saccade
    assert max(memory[off:]) < 0.0 and max(target[off:]) < 0.0  # and it does not come back
    assert off < 15  # the hold lasts while the memory decays, not much longer


def test_without_the_hold_a_driven_memory_outlives_the_pulse():
    # The failure the hold prevents, reproduced: the pulse ends while the target field still feeds the memory.
    eof, memory, _ = _after_end_of_fixation(0.0)
    off = next(i for i, f in enumerate(eof) if f < 0.5)
    assert max(memory[off:]) > 0.0
