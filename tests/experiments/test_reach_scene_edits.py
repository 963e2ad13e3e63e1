"""run_reach's scene edits: one object per target, the previous one removed first, nothing removed that was never
placed (over the bus such a removal is a refusal the body logs and counts in its diagnostics)."""

from __future__ import annotations

import numpy as np

from experiments.reach import OBJECT, ReachConfig, run_reach
from lookreach.interfaces import Telemetry


class _Kinematics:
    def gaze_on_table(self, head_q):
        return np.zeros(2)


class _RecordingRig:
    """A rig whose brain reports a finished reach at every step; records the scene edits in order."""

    kinematics = _Kinematics()

    def __init__(self):
        self.calls: list[tuple[str, str]] = []
        self.scene: set[str] = set()
        self.reaches = 0

    def set_mode(self, mode, cue_hue=None):
        self.calls.append(("mode", mode))

    def reset(self):
        self.calls.append(("reset", ""))

    def add(self, obj):
        assert obj.name not in self.scene, f"{obj.name} placed twice"
        self.scene.add(obj.name)
        self.calls.append(("add", obj.name))

    def remove(self, name):
        assert name in self.scene, f"removed {name}, which is not on the table"
        self.scene.discard(name)
        self.calls.append(("remove", name))

    def step(self):
        self.reaches += 1
        peaks = {"hand_pos": (0.6, 0.0, 0.1), "head_q": (0.0, 0.8)}
        return Telemetry(0.01 * self.reaches, {}, peaks, {}, {"org.reaches": self.reaches})


def test_each_target_gets_one_object_and_nothing_absent_is_removed():
    rig = _RecordingRig()
    targets = ((0.5, -0.1), (0.6, 0.0), (0.7, 0.1))
    report = run_reach(rig, ReachConfig(targets=targets, max_steps_per_target=5))
    edits = [c for c in rig.calls if c[0] in ("add", "remove")]
    assert edits == [("add", OBJECT), ("remove", OBJECT), ("add", OBJECT), ("remove", OBJECT), ("add", OBJECT)]
    assert report["summary"]["n"] == len(targets)
