"""``reset()`` of both rigs: the hand back at its initial position, the learned state kept; ``run_reach`` restarts the
rig before each target after the first and removes only the object it placed."""

from __future__ import annotations

import numpy as np
import pytest

from body import BodyConfig
from experiments.reach import ReachConfig, run_reach
from experiments.rig import BusRig, InProcessRig
from lookreach.interfaces import Telemetry

HAND0 = np.array(BodyConfig().initial_hand)


def _hand(tel: Telemetry) -> np.ndarray:
    return np.array(tel.peaks["hand_pos"][:2])


def _move_hand(rig, distance: float = 0.05, max_steps: int = 1000) -> Telemetry:
    rig.set_mode("learn")
    for _ in range(max_steps):
        tel = rig.step()
        if np.hypot(*(_hand(tel) - HAND0)) > distance:
            return tel
    raise AssertionError(f"the hand did not move {distance} m in {max_steps} steps")


def test_bus_rig_reset_brings_the_hand_back_and_the_lockstep_loop_goes_on():
    with BusRig(seed=0) as rig:
        before = _move_hand(rig)
        rig.reset()
        first = rig.step()
        assert first.time < 0.05, "the first step after reset() must be of the reset body (time from 0)"
        assert np.hypot(*(_hand(first) - HAND0)) < 0.01
        assert first.counters["org.goals_left"] == before.counters["org.goals_left"], "learned progress is kept"
        times = [rig.step().time for _ in range(20)]
        assert np.allclose(np.diff([first.time, *times]), 0.01, atol=1e-6)
        assert rig.control("brain/mode")["mode"] == "learn", "the mode is kept"
        rig.remove("not_on_the_table")  # absent: nothing to do, and no refused request at the body
        rejected = rig.control("body/status")["rejected"]
        assert not [k for k in rejected if "scene/remove" in k], rejected


def test_in_process_rig_reset_brings_the_hand_back():
    from brain.controller import Brain, BrainConfig

    rig = InProcessRig(Brain(BrainConfig(seed=0)))
    before = _move_hand(rig)
    rig.reset()
    assert rig.obs.time == 0.0 and np.hypot(*(rig.obs.hand_pos[:2] - HAND0)) < 1e-6
    first = rig.step()
    assert first.time == 0.0 and first.counters["org.goals_left"] == before.counters["org.goals_left"]


class _FakeRig:
    """Reaches at once wherever the object is: records resets and scene edits in order."""

    def __init__(self) -> None:
        self.kinematics = type("K", (), {"gaze_on_table": staticmethod(lambda q: None)})()
        self.calls: list[str] = []
        self.reaches = 0
        self.t = 0.0
        self.target = None

    def reset(self) -> None:
        self.calls.append("reset")

    def set_mode(self, mode, cue=None) -> None:
        pass

    def remove(self, name) -> None:
        if self.target is None:  # as the real rigs: removing what is not on the table does nothing
            return
        self.calls.append("remove")
        self.target = None

    def add(self, obj) -> None:
        assert self.target is None, f"{obj.name} placed with another object still on the table"
        self.calls.append("add")
        self.target = obj.position[:2]

    def step(self) -> Telemetry:
        self.t += 0.01
        self.reaches += 1
        return Telemetry(
            self.t, {}, {"hand_pos": (*self.target, 0.1), "head_q": (0.0, 0.9)}, {}, {"org.reaches": self.reaches}
        )


@pytest.mark.parametrize("restart", [True, False])
def test_run_reach_resets_the_rig_before_each_target_after_the_first(restart):
    rig = _FakeRig()
    report = run_reach(rig, ReachConfig(targets=((0.6, 0.0), (0.65, 0.05), (0.5, -0.1)), restart=restart))
    assert report["summary"]["reached"] == 3
    expected = (
        ["add", "reset", "remove", "add", "reset", "remove", "add"]
        if restart
        else ["add", "remove", "add", "remove", "add"]
    )
    assert rig.calls == expected


def test_run_reach_can_run_again_on_the_same_rig():
    # The second run's first target used to be added beside the first run's last object (SceneError in the rigs).
    rig = _FakeRig()
    cfg = ReachConfig(targets=((0.6, 0.0), (0.65, 0.05)))
    run_reach(rig, cfg)
    report = run_reach(rig, cfg)
    assert report["summary"]["reached"] == 2
    first, second = ["add", "reset", "remove", "add"], ["remove", "add", "reset", "remove", "add"]
    assert rig.calls == first + second


def test_a_bus_rig_that_fails_to_start_ends_its_processes(monkeypatch):
    """A failure after the processes started (here: the first reset) leaves none of them running, and the error
    reaches the caller."""
    import subprocess

    from experiments import rig as rig_module

    started = []
    real_popen = subprocess.Popen

    def recording_popen(*args, **kwargs):
        proc = real_popen(*args, **kwargs)
        started.append(proc)
        return proc

    def failing_restart(self):
        raise rig_module.RigError("no reply from control/brain/reset (made up for this test)")

    monkeypatch.setattr(rig_module.subprocess, "Popen", recording_popen)
    monkeypatch.setattr(BusRig, "_restart", failing_restart)
    with pytest.raises(rig_module.RigError, match="made up"):
        BusRig(seed=0)
    assert len(started) == 2
    assert all(proc.poll() is not None for proc in started)  # both ended (close() waits for them)
