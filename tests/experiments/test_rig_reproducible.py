"""Bus experiments are reproducible: the rig gates the body (``control/body/run``) and edits only while it is held,
so scene edits, mode changes and resets land at the same period in every run, whatever the machine's timing."""

from __future__ import annotations

import numpy as np
import pytest

from body import SceneObject
from experiments.rig import BusRig

SCRIPT = {  # step of the experiment -> what it does then (odd steps, on purpose not multiples of the lead)
    7: ("add", SceneObject("ball", "red", "sphere", 0.05, (0.6, 0.05), stand=0.129)),
    41: ("mode", "reach"),
    63: ("move", None),
    97: ("reset", None),
    113: ("remove", "ball"),
}
STEPS = 160


def _run(lead: int) -> np.ndarray:
    rows = []
    with BusRig(seed=0, lead=lead) as rig:
        rig.set_mode("learn")
        for k in range(STEPS):
            what, arg = SCRIPT.get(k, (None, None))
            if what == "add":
                rig.add(arg)
            elif what == "mode":
                rig.set_mode(arg, 0.0)
            elif what == "move":
                rig._edit("scene/move", {"name": "ball", "x": 0.5, "y": -0.1})
            elif what == "reset":
                rig.reset()
            elif what == "remove":
                rig.remove(arg)
            tel = rig.step()
            # time, hand (x, y, z), head (pan, tilt), then every node's activation: the whole brain, not just the arm
            nodes = (v for _, v in sorted(tel.nodes.items()))
            rows.append([tel.time, *tel.peaks["hand_pos"], *tel.peaks["head_q"], *nodes])
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("lead", [1, 3, 10])  # 3: the default
def test_two_bus_runs_with_edits_give_identical_trajectories(lead):
    a, b = _run(lead), _run(lead)
    assert a.shape == b.shape and a.shape[0] == STEPS
    assert np.array_equal(a, b), f"the runs differ first at step {int(np.argmax(np.any(a != b, axis=1)))}"
    # The run did something: the hand moved (learning, then reaching) and the reset took time back to 0.
    assert np.ptp(a[:97, 1:3], axis=0).max() > 0.01
    assert a[97, 0] == 0.0 and a[96, 0] > 0.5
