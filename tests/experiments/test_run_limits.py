"""How long a run may take: it scales with what was asked for (a limit per saccade, per reach), a stalled run stops
and says so, and an absurd size is refused before anything runs."""

from __future__ import annotations

import numpy as np
import pytest

from body import SceneObject
from body.kinematics import Kinematics
from body.scene import MAX_OBJECTS, SceneError, scene_from_dict
from experiments import MAX_REACHES, MAX_SACCADES
from experiments.learn_look import LearnLookConfig, free_position, run_learn_look
from experiments.reach import SequenceConfig, run_sequence
from experiments.rig import default_intrinsics
from lookreach.cli import main
from lookreach.interfaces import Telemetry

BALLS = [
    SceneObject("red_ball", "red", "sphere", 0.05, (0.5, 0.1), stand=0.129),
    SceneObject("blue_ball", "blue", "sphere", 0.05, (0.6, -0.1), stand=0.129),
]


class CountingRig:
    """A rig whose brain completes an event (a reach, or a saccade and its fixation) every ``every`` steps, for
    ``events`` events, then none: the experiments' bookkeeping without the robot."""

    def __init__(self, every: int, events: int, counter: str):
        self.every, self.events, self.counter = every, events, counter
        self.kinematics = Kinematics(default_intrinsics())
        self.steps = 0

    def add(self, obj) -> None:
        pass

    def remove(self, name) -> None:
        pass

    def set_mode(self, mode, cue) -> None:
        pass

    def step(self) -> Telemetry:
        self.steps += 1
        n = min(self.steps // self.every, self.events)
        counters = {"look.saccades": n, "look.fixations": n} if self.counter == "look" else {"org.reaches": n}
        peaks = {"head_q": (0.0, 0.9), "hand_pos": (0.5, 0.1, 0.154), "look.predicted_gaze_rad": (0.0, 0.9)}
        return Telemetry(time=0.01 * self.steps, peaks=peaks, counters=counters)


def test_a_long_sequence_is_not_cut_short_by_a_fixed_limit():
    """40 reaches 10 s apart: 40,000 steps, twice the 20,000 the sequence once had in all (it stopped at 20)."""
    rig = CountingRig(every=1000, events=40, counter="org")
    report = run_sequence(rig, BALLS, SequenceConfig(reaches=40))
    assert report["summary"]["n"] == 40 and report["summary"]["stopped"] is None
    assert rig.steps == 40_000  # and not a step more


def test_a_sequence_without_reaches_stops_after_its_limit_per_reach_and_says_so():
    rig = CountingRig(every=500, events=3, counter="org")
    report = run_sequence(rig, BALLS, SequenceConfig(reaches=5, max_steps_per_reach=2000))
    s = report["summary"]
    assert s["n"] == 3
    assert (
        s["stopped"] == "3 of 5 reaches: none in the last 2000 steps (35 s of robot time in all; the limit is "
        "max_steps_per_reach)"
    )
    assert rig.steps == 3 * 500 + 2000  # not one step waited longer


def test_a_long_learn_look_is_not_cut_short_by_a_fixed_limit():
    """1500 saccades 1.5 s apart: 225,000 steps, past the 200,000 a learn-look run once had in all."""
    rig = CountingRig(every=150, events=1500, counter="look")
    report = run_learn_look(rig, LearnLookConfig(saccades=1500))
    assert report["summary"]["n"] == 1500 and report["summary"]["stopped"] is None
    assert rig.steps == 225_000


def test_a_learn_look_without_saccades_stops_after_its_limit_per_saccade_and_says_so():
    rig = CountingRig(every=150, events=4, counter="look")
    report = run_learn_look(rig, LearnLookConfig(saccades=10, max_steps_per_saccade=1000))
    assert report["summary"]["n"] == 4
    assert report["summary"]["stopped"] == (
        "4 of 10 saccades: none completed in the last 1000 steps (16 s of robot time in all; the limit is "
        "max_steps_per_saccade)"
    )
    assert rig.steps == 4 * 150 + 1000  # as many steps after the last cycle as the limit, not one more or less


def test_a_limit_on_the_whole_run_still_applies():
    rig = CountingRig(every=100, events=100, counter="org")
    report = run_sequence(rig, BALLS, SequenceConfig(reaches=50, max_steps=1050))
    assert report["summary"]["n"] == 10
    assert report["summary"]["stopped"].startswith("10 of 50 reaches in the sequence's limit of 1050 steps")


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: LearnLookConfig(saccades=0), "0 saccades; a learn-look run takes 1 to 100,000"),
        (lambda: LearnLookConfig(saccades=MAX_SACCADES + 1), "100001 saccades; a learn-look run takes 1 to 100,000"),
        (lambda: LearnLookConfig(max_steps_per_saccade=0), "max_steps_per_saccade and max_steps must be positive"),
        (lambda: LearnLookConfig(max_steps=0), "max_steps_per_saccade and max_steps must be positive"),
        (lambda: LearnLookConfig(max_steps_per_saccade=float("nan")), "max_steps must be positive integers"),
        (lambda: SequenceConfig(reaches=0), "0 reaches; a sequence takes 1 to 10,000"),
        (lambda: SequenceConfig(reaches=MAX_REACHES + 1), "10001 reaches; a sequence takes 1 to 10,000"),
        (lambda: SequenceConfig(reaches=2.5), "2.5 reaches; a sequence takes 1 to 10,000"),
        (lambda: SequenceConfig(max_steps_per_reach=0), "max_steps_per_reach and max_steps must be positive"),
        (lambda: SequenceConfig(max_steps=0), "max_steps_per_reach and max_steps must be positive"),
    ],
)
def test_run_sizes_out_of_range_are_refused(make, message):
    with pytest.raises(ValueError) as err:
        make()
    assert message in str(err.value)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["learn-look", "--saccades", "100001"], "--saccades: expected a number of saccades in 1..100,000, got 100001"),
        (["learn", "--saccades", "1e9"], "--saccades: expected a number of saccades in 1..100,000, got '1e9'"),
        (
            ["sequence", "--scene", "three", "--reaches", "10001"],
            "--reaches: expected a number of reaches in 1..10,000",
        ),
        (["demo", "--sequence-reaches", "20000"], "--sequence-reaches: expected a number of reaches in 1..10,000"),
        (["demo", "--jobs", "17"], "--jobs: expected a number of runs at a time in 1..16, got 17"),
    ],
)
def test_the_commands_refuse_absurd_run_sizes(argv, message, tmp_path, capsys):
    common = {"learn-look": ["--out", "o", "--report", "r"], "learn": ["--out", "m.npz", "--report", "r"]}
    common["sequence"] = ["--maps", "m.npz", "--report", "r"]
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, *common.get(argv[0], [])])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def _balls(n: int) -> list[dict]:
    """n 1 cm balls on a 2 cm lattice over the table, clear of each other."""
    return [
        {
            "name": f"b{i}",
            "colour": "red",
            "shape": "sphere",
            "size": 0.01,
            "position": [0.05 + 0.02 * (i % 50), -0.5 + 0.02 * (i // 50)],
        }
        for i in range(n)
    ]


def test_a_scene_holds_at_most_max_objects():
    scene = scene_from_dict({"objects": _balls(MAX_OBJECTS)})
    assert len(scene) == MAX_OBJECTS
    with pytest.raises(SceneError, match=f"at most {MAX_OBJECTS} objects; remove one first"):
        scene.add(SceneObject("one_more", "blue", "sphere", 0.01, (0.9, 0.5)))
    assert len(scene) == MAX_OBJECTS  # nothing changed
    with pytest.raises(SceneError, match=f"objects: {MAX_OBJECTS + 1} objects; a scene holds at most {MAX_OBJECTS}"):
        scene_from_dict({"objects": _balls(MAX_OBJECTS + 1)})


def test_learn_look_leaves_room_for_its_ball_on_a_full_table():
    full = scene_from_dict({"objects": _balls(MAX_OBJECTS)}).objects
    with pytest.raises(ValueError, match=f"{MAX_OBJECTS} objects leave no room for learn-look's ball"):
        free_position(np.random.default_rng(0), LearnLookConfig(), full)
