"""An in-process replay of one saccade with a learned gain map, for the field snapshots of the figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from body import SceneObject


def saccade_snapshots(maps: Path, colour: str, seed: int = 0, position=(0.68, 0.18)):
    """Fields at their telling moments during one saccade to an object at ``position``, and the node trace."""
    from body.scene import NAMED_COLOURS
    from brain.controller import Brain, BrainConfig
    from brain.perception import hue_of_rgb
    from experiments.rig import InProcessRig

    brain = Brain(BrainConfig(seed=seed))
    brain.load_maps(maps)
    rig = InProcessRig(brain)
    rig.add(SceneObject("target", colour, "sphere", 0.05, position))
    rig.set_mode("look", hue_of_rgb(NAMED_COLOURS[colour]))
    sim = brain.sim
    snaps: dict[str, np.ndarray] = {}
    trace = []
    moments = {
        "look.trigger": ("perceptual", "target", "target_memory"),
        "look.adapt": ("error",),
        "look.eof": ("motor_memory", "gaze_prediction"),
    }
    for _ in range(400):
        tel = rig.step()
        trace.append(
            {
                "t": tel.time,
                "head_q": list(tel.peaks["head_q"]),
                **{k: v for k, v in tel.nodes.items() if k.startswith("look.")},
            }
        )
        for node, fields in moments.items():
            if tel.nodes[node] > 0.5 and fields[0] not in snaps:
                for f in fields:
                    u = sim.activation(f)
                    snaps[f] = (u.max(axis=2) if u.ndim == 3 else u).copy()
        if tel.counters["look.fixations"] >= 1:
            break
    return snaps, trace
