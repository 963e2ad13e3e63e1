"""Scene files: the shipped ones load and lie in the workspace; bad fields are refused by name."""

from __future__ import annotations

import json

import pytest

from body import SceneObject, load_scene
from body import model as M
from body.scene import SceneError, shipped_scenes

GOOD = {"name": "ball", "colour": "red", "shape": "sphere", "size": 0.05, "position": [0.6, 0.0]}


def write(tmp_path, objects, **extra):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"objects": objects, **extra}))
    return p


def test_shipped_scenes_load_and_lie_in_the_workspace():
    assert {"one", "three", "arc", "grid"} <= set(shipped_scenes())
    counts = {"one": 1, "three": 3, "arc": 9}
    for name in ("one", "three", "arc", "grid"):
        scene = load_scene(name)
        if name in counts:
            assert len(scene) == counts[name]
        for o in scene.objects:
            x, y = o.position
            assert M.WORKSPACE_X[0] - 1e-9 <= x <= M.WORKSPACE_X[1] + 1e-9, (name, o)
            assert M.WORKSPACE_Y[0] - 1e-9 <= y <= M.WORKSPACE_Y[1] + 1e-9, (name, o)
    assert len(load_scene("grid")) == 5 * 7


def test_sequence_scenes_give_each_object_its_own_hue():
    """The sequences' inhibition of return acts on the colour just fixated: two objects of one hue would be one."""
    import colorsys

    for name in ("three", "arc"):
        hues = [360.0 * colorsys.rgb_to_hsv(*(c / 255.0 for c in o.colour))[0] for o in load_scene(name).objects]
        gaps = [abs((a - b + 180.0) % 360.0 - 180.0) for i, a in enumerate(hues) for b in hues[i + 1 :]]
        assert min(gaps) > 25.0, (name, hues)


def test_scene_by_path_round_trips(tmp_path):
    p = write(
        tmp_path,
        [
            GOOD,
            {
                **GOOD,
                "name": "b2",
                "colour": [20, 200, 40],
                "shape": "box",
                "size": [0.04, 0.05, 0.03],
                "position": [0.5, 0.1],
                "yaw": 15,
            },
        ],
    )
    scene = load_scene(p)
    assert [o.name for o in scene.objects] == ["ball", "b2"]
    scene.save(tmp_path / "again.json")
    again = load_scene(tmp_path / "again.json")
    assert again.objects == scene.objects


@pytest.mark.parametrize(
    "index, change, field",
    [
        (1, {"position": [2.5, 0.0]}, "objects[1].position"),
        (1, {"position": [0.6]}, "objects[1].position"),
        (1, {"position": ["a", 0.1]}, "objects[1].position[0]"),
        (1, {"colour": "chartreuse"}, "objects[1].colour"),
        (1, {"colour": [300, 0, 0]}, "objects[1].colour"),
        (1, {"colour": "magenta"}, "objects[1].colour"),
        (1, {"colour": [230, 30, 215]}, "objects[1].colour"),
        (1, {"shape": "torus"}, "objects[1].shape"),
        (1, {"shape": 3}, "objects[1].shape"),
        (1, {"size": -0.1}, "objects[1].size"),
        (1, {"size": "big"}, "objects[1].size"),
        (1, {"size": [0.1, 0.1]}, "objects[1].size"),
        (1, {"name": ""}, "objects[1].name"),
        (1, {"name": "ball"}, "objects[1].name"),
        (1, {"name": "two\nlines"}, "objects[1].name"),
        (1, {"name": "ball\u202e"}, "objects[1].name"),
        (1, {"weight": 3}, "objects[1].weight"),
        (1, {"yaw": "north"}, "objects[1].yaw"),
        # An integer too large for a float (was an OverflowError traceback from math.isfinite).
        (1, {"position": [10**400, 0.1]}, "objects[1].position[0]"),
        (1, {"stand": 10**400}, "objects[1].stand"),
    ],
)
def test_bad_field_is_refused_by_name(tmp_path, index, change, field):
    objs = [GOOD, {**GOOD, "name": "other", "position": [0.5, 0.1]}]
    objs[index] = {**objs[index], **change}
    with pytest.raises(SceneError) as err:
        load_scene(write(tmp_path, objs))
    assert str(err.value).startswith(field + ":"), str(err.value)
    assert isinstance(err.value, ValueError)


def test_a_huge_position_is_written_short_in_the_message(tmp_path):
    with pytest.raises(SceneError) as err:
        load_scene(write(tmp_path, [{**GOOD, "position": [1e308, 1e308]}]))
    assert "(1e+308, 1e+308) puts the object" in str(err.value) and len(str(err.value)) < 300


@pytest.mark.parametrize("missing", ["name", "colour", "shape", "size", "position"])
def test_missing_field_is_named(tmp_path, missing):
    obj = {k: v for k, v in GOOD.items() if k != missing}
    with pytest.raises(SceneError, match=rf"^objects\[0\]\.{missing}: missing"):
        load_scene(write(tmp_path, [obj]))


def test_bad_file_level(tmp_path):
    with pytest.raises(SceneError, match="^objects: "):
        load_scene(write(tmp_path, {"not": "a list"}))
    p = tmp_path / "broken.json"
    p.write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        load_scene(p)
    with pytest.raises(SceneError, match="no shipped scene"):
        load_scene("no_such_scene")
    p.write_bytes(b"\xff\xfe{}")  # not UTF-8 (was a UnicodeDecodeError traceback from every command)
    with pytest.raises(SceneError, match="is not UTF-8 text"):
        load_scene(p)
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path)  # a folder
    with pytest.raises(SceneError, match="is larger than 16 MB"):  # was read whole until memory ran out
        load_scene("/dev/zero")
    p.write_text('{"objects": ' + "[" * 100_000 + "]" * 100_000 + "}")  # was a RecursionError traceback
    with pytest.raises(SceneError, match="not valid JSON: nested too deeply"):
        load_scene(p)
    p.write_text('{"objects": [{"name": "a", "position": [0.5, 0.1], "position": [0.6, 0.0]}]}')  # json keeps the last
    with pytest.raises(SceneError, match="not valid JSON: key 'position' appears twice in one object"):
        load_scene(p)


def test_live_edits(body):
    scene = body.scene
    n = len(scene)
    name = scene.add(SceneObject("extra", "yellow", "cylinder", [0.04, 0.05], (0.7, 0.2)))
    assert name == "extra" and len(scene) == n + 1
    moved = scene.move("extra", 0.45, -0.25)
    assert moved.position == (0.45, -0.25) and scene.get("extra").centre == (0.45, -0.25, 0.025)
    with pytest.raises(SceneError, match="^position"):
        scene.move("extra", 5.0, 0.0)
    with pytest.raises(SceneError, match="^name"):
        scene.add(SceneObject("extra", "red", "sphere", 0.05, (0.5, 0.0)))
    scene.remove("extra")
    assert "extra" not in scene and len(scene) == n
    with pytest.raises(SceneError, match="^name"):
        scene.remove("extra")


def test_an_object_on_a_stand_is_raised_and_a_bad_stand_is_refused_by_name(tmp_path):
    scene = load_scene(write(tmp_path, [{**GOOD, "stand": 0.12}]))
    ball = scene.get("ball")
    assert ball.centre == pytest.approx((0.6, 0.0, 0.145)) and ball.height == pytest.approx(0.17)
    assert ball.to_dict()["stand"] == pytest.approx(0.12)
    assert "stand" not in load_scene(write(tmp_path, [GOOD])).get("ball").to_dict()
    for bad in (-0.01, 0.5, "high", float("nan")):
        with pytest.raises(SceneError, match=r"objects\[0\]\.stand"):
            load_scene(write(tmp_path, [{**GOOD, "stand": bad}]))


def test_moving_an_object_keeps_its_stand_and_everything_but_its_position():
    from body import Scene

    scene = Scene()
    ball = SceneObject("ball", "red", "sphere", 0.05, (0.6, 0.1), yaw=10.0, stand=0.129)
    scene.add(ball)
    moved = scene.move("ball", 0.5, -0.15)  # the stand used to be dropped: the ball fell to the table
    assert moved.position == (0.5, -0.15)
    assert (moved.stand, moved.yaw, moved.colour, moved.size) == (0.129, 10.0, ball.colour, ball.size)
    assert scene.get("ball") == moved
