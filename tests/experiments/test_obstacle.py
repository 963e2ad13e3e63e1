"""The obstacle run: a grey post on the straight path, declared to the brain; the hand keeps clear of it and still
reaches the target, while the same run without the declaration goes through the post."""

from __future__ import annotations

import json

import numpy as np
import pytest

from body import Body, BodyConfig, Scene, SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import Retina
from brain.reaching import ArmParams
from experiments.cli import write_json
from experiments.obstacle import POST, POST_COLOUR, ObstacleConfig, figure, run_obstacle, segment_clearance
from experiments.reach import OBJECT
from experiments.rig import InProcessRig
from tests.reaching.conftest import GOALS, learned_reach  # noqa: F401 (the fixture: a map learned on GOALS)

# A target inside the 3 x 3 grid of GOALS (between two nodes), so the small learned map can find it; the post on the
# straight line from the hand's start to it. The map of this small run reads the target out up to ~5 cm off (as in
# tests/reaching/test_learning.py, which allows 7 cm for the same map); a brain that does not use it is tens of cm off.
TARGET = (0.60, 0.05)
ERROR_BOUND_M = 0.07


def _post(colour, cfg: ObstacleConfig) -> SceneObject:
    return SceneObject("post", colour, "cylinder", (2 * cfg.radius, cfg.height), cfg.obstacle)


def test_the_grey_post_is_seen_but_gives_the_perceptual_field_no_colour():
    cfg = ObstacleConfig()
    retina = Retina()

    def look(objects):
        obs = Body(BodyConfig(), scene=Scene.of(objects)).reset()
        return obs.image.astype(int), retina(obs.image).copy()

    img0, empty = look([])
    img_grey, grey = look([_post(POST_COLOUR, cfg)])
    img_red, red = look([_post("red", cfg)])
    assert (np.abs(img_grey - img0).max(axis=2) > 30).sum() > 50, "the post must be in the camera's view"
    assert np.abs(grey - empty).max() < 0.05, "a grey post must add no colour strength"
    assert (red - empty).max() > 0.3  # the same post in red would (so the check above can fail)


def test_the_default_post_stands_on_the_straight_line_from_the_start_to_the_target():
    cfg = ObstacleConfig()
    assert cfg.start == BodyConfig().initial_hand
    R = ArmParams().hand_radius
    assert segment_clearance(cfg.start, cfg.target, cfg.obstacle, cfg.radius, R) == pytest.approx(-cfg.radius - R)
    for bad in (dict(along=0.0), dict(along=1.2), dict(radius=0.0), dict(max_steps=0)):
        with pytest.raises(ValueError):
            ObstacleConfig(**bad)


def test_lookreach_obstacle_refuses_a_target_off_the_table_before_any_robot_starts(tmp_path, capsys):
    from lookreach.cli import main

    maps = tmp_path / "maps.npz"
    maps.write_bytes(b"")  # never read: the target is checked first
    for target in (["3.0", "0.0"], ["nan", "0.0"]):
        with pytest.raises(SystemExit) as exc:
            main(["obstacle", "--maps", str(maps), "--report", str(tmp_path / "o.json"), "--target", *target])
        assert exc.value.code == 2
        assert "--target" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()


@pytest.mark.slow
def test_hand_keeps_clear_of_the_declared_post_and_reaches_the_target(learned_reach, tmp_path):  # noqa: F811
    _, maps, _ = learned_reach
    assert min(g[0] for g in GOALS) <= TARGET[0] <= max(g[0] for g in GOALS)
    assert min(g[1] for g in GOALS) <= TARGET[1] <= max(g[1] for g in GOALS)
    brain = Brain(BrainConfig(seed=5))
    brain.load_maps(maps)
    rig = InProcessRig(brain)
    cfg = ObstacleConfig(target=TARGET)
    report = run_obstacle(rig, cfg)
    s = report["summary"]
    free, declared = report["without_obstacle"], report["with_obstacle"]
    assert np.allclose(free["start"], declared["start"], atol=1e-6)  # both runs start from the same posture
    # the control: the post on the table but not declared, the hand goes through it
    assert s["straight_line_hits"]
    assert free["reached"] and free["min_clearance_m"] < 0.0, free["min_clearance_m"]
    # declared: the hand keeps clear all the way and still reaches the target
    assert declared["reached"], declared
    assert declared["min_clearance_m"] > 0.0, declared["min_clearance_m"]
    assert declared["error_m"] < ERROR_BOUND_M, declared["error_m"]
    assert s["min_clearance_m"] == declared["min_clearance_m"]
    # the detour is the obstacle's doing: away from the post, the two paths end at the same place
    assert np.hypot(*np.subtract(free["hand"], declared["hand"])) < 0.02
    assert brain.obstacles == [] and not free["declared"]  # the control ran last, with nothing declared
    assert POST in rig.body.scene and OBJECT in rig.body.scene  # the post stood on the table in both runs
    write_json(tmp_path / "obstacle.json", report)
    assert json.loads((tmp_path / "obstacle.json").read_text())["summary"]["straight_line_hits"] is True
    assert figure(report, tmp_path / "obstacle.png").stat().st_size > 10_000


@pytest.mark.slow
def test_lookreach_obstacle_over_the_bus_writes_report_and_figure(learned_reach, tmp_path):  # noqa: F811
    from lookreach.cli import main

    _, maps, _ = learned_reach
    out = tmp_path / "obstacle.json"
    assert main(["obstacle", "--maps", str(maps), "--report", str(out), "--target", *map(str, TARGET)]) == 0
    report = json.loads(out.read_text())
    assert report["rig"] == "bus"
    declared, free = report["with_obstacle"], report["without_obstacle"]
    assert declared["declared"] and not free["declared"]
    assert free["min_clearance_m"] < 0.0 < declared["min_clearance_m"]  # the declaration went over the bus
    assert declared["reached"] and declared["error_m"] < ERROR_BOUND_M
    assert (tmp_path / "obstacle_paths.png").stat().st_size > 10_000
