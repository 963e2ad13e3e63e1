"""The reaching commands reject bad arguments with a message (exit status 2), before any robot is started."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lookreach.cli import main


def _fails(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    return capsys.readouterr().err


def test_reach_without_a_maps_file_is_an_error(tmp_path, capsys):
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6, "y": 0.0}]))
    err = _fails(
        [
            "reach",
            "--maps",
            str(tmp_path / "none.npz"),
            "--targets",
            str(targets),
            "--report",
            str(tmp_path / "r.json"),
            "--in-process",
        ],
        capsys,
    )
    assert "no such maps file" in err


def test_reach_with_malformed_targets_is_an_error(tmp_path, capsys):
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6}]))
    err = _fails(
        [
            "reach",
            "--maps",
            str(tmp_path / "m.npz"),
            "--targets",
            str(targets),
            "--report",
            str(tmp_path / "r.json"),
            "--in-process",
        ],
        capsys,
    )
    assert "--targets" in err


def test_learn_grid_must_be_positive(tmp_path, capsys):
    err = _fails(
        ["learn", "--grid", "0", "--out", str(tmp_path / "m.npz"), "--report", str(tmp_path / "r.json")], capsys
    )
    assert "--grid" in err


def test_sequence_with_an_unknown_scene_is_an_error(tmp_path, capsys):
    err = _fails(
        [
            "sequence",
            "--scene",
            "no-such-scene",
            "--maps",
            str(tmp_path / "m.npz"),
            "--report",
            str(tmp_path / "r.json"),
            "--in-process",
        ],
        capsys,
    )
    assert "--scene" in err


def test_reach_with_a_target_off_the_table_is_an_error_before_any_reach(tmp_path, capsys):
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6, "y": 0.0}, {"x": 5.0, "y": 0.0}]))
    report = tmp_path / "r.json"
    err = _fails(
        ["reach", "--maps", str(tmp_path / "m.npz"), "--targets", str(targets), "--report", str(report)], capsys
    )
    assert "--targets: target 1" in err and "off the table" in err, err
    assert not report.exists()


def test_a_targets_list_longer_than_a_run_takes_is_an_error_before_any_reach(tmp_path, capsys):
    from experiments.reach import MAX_TARGETS

    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6, "y": 0.0}] * (MAX_TARGETS + 1)))
    report = tmp_path / "r.json"
    err = _fails(
        ["reach", "--maps", str(tmp_path / "m.npz"), "--targets", str(targets), "--report", str(report)], capsys
    )
    assert f"--targets: {MAX_TARGETS + 1} targets; a run takes 1 to {MAX_TARGETS:,}" in err, err
    assert not report.exists()


@pytest.mark.parametrize("command", ["reach", "sequence"])
def test_an_unreadable_maps_file_is_an_error_before_the_bus_processes_start(tmp_path, capsys, monkeypatch, command):
    import experiments.rig

    def no_rig(*args, **kwargs):
        raise AssertionError("a rig was started")

    monkeypatch.setattr(experiments.rig, "BusRig", no_rig)
    maps = tmp_path / "m.npz"
    maps.write_bytes(b"not a maps file")
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6, "y": 0.0}]))
    extra = ["--targets", str(targets)] if command == "reach" else ["--scene", "three"]
    err = _fails([command, "--maps", str(maps), *extra, "--report", str(tmp_path / "r.json")], capsys)
    assert "not a readable lookreach maps file" in err, err


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["learn-look", "--colour", "grey"], "cannot see it"),
        (["learn-look", "--colour", "green", "--scene", "three"], "'green_post'"),
        (["reach", "--colour", "white", "--maps", "m.npz", "--targets", "t.json"], "cannot see it"),
    ],
)
def test_a_target_colour_the_brain_cannot_see_or_tell_apart_is_an_error(tmp_path, capsys, monkeypatch, argv, expected):
    import experiments.cli

    def no_rig(*args, **kwargs):
        raise AssertionError("a rig was started")

    monkeypatch.setattr(experiments.cli, "make_rig", no_rig)
    monkeypatch.setattr(experiments.cli, "_brain_rig", no_rig)
    monkeypatch.chdir(tmp_path)
    extra = ["--report", "r.json"] + (["--out", "out", "--in-process"] if argv[0] == "learn-look" else [])
    err = _fails([*argv, *extra], capsys)
    assert "--colour" in err and expected in err, err


def test_a_sequence_scene_whose_objects_share_a_colour_is_an_error(tmp_path, capsys):
    ball = {"shape": "sphere", "size": 0.05, "stand": 0.129}
    scene = tmp_path / "s.json"
    objects = [
        {"name": "a", "colour": "red", "position": [0.6, 0.0], **ball},
        {"name": "b", "colour": "blue", "position": [0.5, 0.2], **ball},
        {"name": "c", "colour": [200, 40, 30], "position": [0.5, -0.1], **ball},
    ]
    scene.write_text(json.dumps({"objects": objects}))
    err = _fails(["sequence", "--maps", "m.npz", "--scene", str(scene), "--report", str(tmp_path / "r.json")], capsys)
    assert "'c'" in err and "'a'" in err and "hue bin" in err, err


def test_colour_checks_follow_the_retina():
    from body.scene import SceneObject
    from experiments.colours import check_sequence_colours, check_visible, visible

    assert visible((220, 30, 30)) and not visible((128, 128, 128)) and not visible((30, 0, 0))  # dark: value 0.12
    with pytest.raises(ValueError, match="cannot see"):
        check_visible("dark red", (30, 0, 0))
    ball = {"shape": "sphere", "size": 0.05}
    dark = SceneObject("dark", (30, 0, 0), position=(0.5, 0.1), **ball)
    red = SceneObject("red", (220, 30, 30), position=(0.6, 0.0), **ball)
    check_sequence_colours([dark, red])  # the dark one is no colour to the brain: nothing to tell apart
    with pytest.raises(ValueError, match="no objects"):
        check_sequence_colours([])
    with pytest.raises(ValueError, match="no object of the scene has a colour the brain can see"):
        check_sequence_colours([dark])


@pytest.mark.parametrize("command", ["reach", "sequence", "learn", "obstacle"])
def test_a_report_that_cannot_be_written_is_an_error_before_the_run(tmp_path, capsys, monkeypatch, command):
    """The report's folder is made and checked first: a run of minutes must not fail only when it writes."""
    import experiments.cli

    def no_rig(*args, **kwargs):
        raise AssertionError("a rig was started")

    monkeypatch.setattr(experiments.cli, "_brain_rig", no_rig)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a_file").write_text("")
    _maps_file(tmp_path / "m.npz", "learned")  # a usable maps file: the report is what is wrong
    (tmp_path / "t.json").write_text(json.dumps([{"x": 0.6, "y": 0.0}]))
    extra = {
        "reach": ["--maps", "m.npz", "--targets", "t.json"],
        "sequence": ["--maps", "m.npz", "--scene", "three"],
        "learn": ["--out", "maps.npz", "--gains", "m.npz"],
        "obstacle": ["--maps", "m.npz"],
    }[command]
    err = _fails([command, *extra, "--report", "a_file/r.json", "--in-process"], capsys)
    assert "--report: a_file exists and is not a folder" in err, err


def test_demo_refuses_an_output_folder_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "results"
    target.write_text("not a folder")
    err = _fails(["demo", "--out", str(target)], capsys)
    assert "--out:" in err and "is not a folder" in err, err
    assert target.read_text() == "not a folder"


def test_a_sequence_puts_objects_lying_on_the_table_on_stands_or_warns(tmp_path, capsys):
    # A ball lying on the table is seen 13 cm below where the gaze met the hand while learning: reached as it lies,
    # it is reached short by parallax (9.6-14 cm in sequences). By default a sequence puts it on a stand, as 'reach'
    # places its targets, and says so; with --stands as-given it stays on the table and the user is warned. Both are
    # said before the run (the unreadable maps file stops it right after).
    scene = tmp_path / "low.json"
    low = {"name": "low", "colour": "red", "shape": "sphere", "size": 0.05, "position": [0.6, 0.1]}
    raised = {**low, "name": "raised", "colour": "blue", "position": [0.6, -0.1], "stand": 0.129}
    scene.write_text(json.dumps({"objects": [low, raised]}))
    maps = tmp_path / "m.npz"
    maps.write_bytes(b"not a maps file")
    argv = ["sequence", "--maps", str(maps), "--scene", str(scene), "--report", str(tmp_path / "r.json")]
    err = _fails(argv, capsys)
    assert "object 'low' put on a stand of 0.129 m (its centre at 15.4 cm)" in err, err
    assert "warning" not in err and "'raised'" not in err, err
    err = _fails([*argv, "--stands", "as-given"], capsys)
    assert "warning: object 'low': its centre is 12.9 cm below" in err, err
    assert "put on a stand" not in err and "'raised'" not in err, err
    err = _fails(["sequence", "--maps", str(maps), "--scene", "three", "--report", str(tmp_path / "r.json")], capsys)
    assert "warning" not in err and "stand" not in err, err


def test_on_stands_raises_only_coloured_objects_lying_low_on_the_table():
    from body import SceneObject, load_scene
    from experiments.reach import HAND_GAZE_HEIGHT, on_stands, parallax_warnings

    shipped = list(load_scene("three").objects) + list(load_scene("arc").objects)
    assert on_stands(shipped) == (shipped, [])  # on stands already
    ball = SceneObject("ball", "red", "sphere", (0.05,), (0.5, 0.1))
    box = SceneObject("box", "green", "box", (0.06, 0.06, 0.04), (0.5, -0.1))
    post = SceneObject("post", "grey", "cylinder", (0.06, 0.15), (0.6, 0.0))  # an obstacle, never a target
    tall = SceneObject("tall", "blue", "cylinder", (0.05, 0.30), (0.7, 0.0))  # centre at 15 cm already
    objects, notes = on_stands([ball, box, post, tall])
    assert [o.stand for o in objects] == [0.129, 0.134, 0.0, 0.0] and len(notes) == 2, notes
    for obj in objects[:2]:
        assert abs(obj.centre[2] - HAND_GAZE_HEIGHT) < 1e-4 and obj.position == (0.5, obj.position[1])
    assert parallax_warnings(objects) == [] and len(parallax_warnings([ball, box])) == 2


def test_parallax_warnings_name_the_stand_that_fixes_them():
    from body import SceneObject, load_scene
    from experiments.reach import parallax_warnings

    assert parallax_warnings(load_scene("three").objects) == []
    assert parallax_warnings(load_scene("arc").objects) == []
    box = SceneObject("box", "green", "box", (0.06, 0.06, 0.04), (0.5, 0.0))  # centre 2 cm above the table
    (text,) = parallax_warnings([box])
    assert "13.4 cm below" in text and "a stand of 0.134 m" in text, text
    tall = SceneObject("tall", "green", "cylinder", (0.05, 0.30), (0.5, 0.0), stand=0.1)  # centre at 25 cm
    (text,) = parallax_warnings([tall])
    assert "9.6 cm above" in text and "a stand of 0.004 m" in text, text
    post = SceneObject("post", "grey", "cylinder", (0.06, 0.15), (0.6, 0.0))  # an obstacle, never a target
    assert parallax_warnings([post]) == []


@pytest.mark.parametrize(
    ("doc", "expected"),
    [
        ([{"x": 0.5, "y": 0.0, "z": 0.2}], "target 0: unknown key 'z'"),
        ([{"x": 0.5, "y": 0.0}, {"x": 0.5, "y": True}], "target 1: x and y must be finite numbers"),
        ([{"x": 0.5, "y": 0.0}, [0.5, 0.0]], 'target 1: expected {"x": .., "y": ..}'),
        ([{"x": "0.5", "y": 0.0}], "target 0: x and y must be finite numbers"),
        ([], "--targets: no targets"),
        ({"x": 0.5, "y": 0.0}, "expected a JSON list"),
    ],
)
def test_reach_targets_are_checked_entry_by_entry(tmp_path, capsys, doc, expected):
    # An unknown key was ignored (a user's "z" silently dropped) and a string or a boolean taken as a number.
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps(doc))
    err = _fails(["reach", "--maps", "m.npz", "--targets", str(targets), "--report", str(tmp_path / "r.json")], capsys)
    assert expected in err, err


def test_an_obstacle_target_off_the_table_is_named_as_the_target(tmp_path, capsys):
    report = str(tmp_path / "r.json")
    err = _fails(["obstacle", "--maps", "m.npz", "--report", report, "--target", "5", "5"], capsys)
    assert "--target: position: (5.000, 5.000)" in err, err  # was the post's place halfway to it, (2.775, 2.300)


def test_an_obstacle_target_so_near_the_start_that_the_post_would_pierce_it_is_refused(tmp_path, capsys):
    report = str(tmp_path / "r.json")
    err = _fails(["obstacle", "--maps", "m.npz", "--report", report, "--target", "0.55", "-0.30"], capsys)
    assert "the post, halfway from the hand's start to the target" in err, err
    assert "'reach_target' at (0.550, -0.300) would reach" in err and "into 'obstacle_post'" in err, err
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("target", [("0.45", "-0.30"), ("0.40", "-0.30"), ("0.60", "-0.28")])
def test_an_obstacle_target_that_leaves_the_hand_no_room_around_the_post_is_refused(tmp_path, capsys, target):
    """Each of these ran 30 s with the hand orbiting the post, against it from the start, or looping at the target."""
    report = str(tmp_path / "r.json")
    err = _fails(["obstacle", "--maps", "m.npz", "--report", report, "--target", *target], capsys)
    assert "--target: the post would stand" in err and "cm from the hand's start (10 cm needed" in err, err
    assert "the target must lie at least 20 cm from the hand's start" in err, err


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[" * 100_000 + "]" * 100_000, "--targets: nested too deeply"),  # was a RecursionError traceback
        ('[{"x": 1' + "0" * 400 + ', "y": 0.0}]', "--targets: target 0: x and y must be finite numbers"),
        ('[{"x": 0.6, "y": 0.0, "x": 0.7}]', "--targets: key 'x' appears twice in one object"),
    ],
)
def test_a_targets_file_too_deep_or_with_a_number_beyond_float_is_an_error(tmp_path, capsys, text, expected):
    targets = tmp_path / "t.json"
    targets.write_text(text)
    argv = ["reach", "--maps", "m.npz", "--targets", str(targets), "--report", str(tmp_path / "r.json")]
    assert expected in _fails(argv, capsys)


def test_a_targets_file_that_is_not_text_is_an_error(tmp_path, capsys):
    targets = tmp_path / "t.json"
    targets.write_bytes(b"\xff\xfe[]")
    argv = ["reach", "--maps", "m.npz", "--targets", str(targets), "--report", str(tmp_path / "r.json")]
    assert f"--targets: {targets} is not UTF-8 text" in _fails(argv, capsys)


def test_a_targets_file_that_never_ends_is_an_error_not_read_into_memory(tmp_path, capsys):
    argv = ["reach", "--maps", "m.npz", "--targets", "/dev/zero", "--report", str(tmp_path / "r.json")]
    assert "--targets: /dev/zero is larger than 16 MB" in _fails(argv, capsys)


def _maps_file(path, reach: str):
    """A maps file with the brain's gain map and a gaze -> hand map that is ``"none"`` (absent), ``"zeros"`` or
    ``"learned"`` (some weights, as a learning run leaves them; nothing here reaches with it)."""

    from brain.controller import Brain, BrainConfig
    from brain.maps import save_maps

    brain = Brain(BrainConfig())
    maps = {"gain_map": brain.looking.gain.W}
    if reach != "none":
        maps["reach_map"] = brain.sim.weights("reach.map").copy()
        assert not maps["reach_map"].any()
        if reach == "learned":
            maps["reach_map"].flat[::97] = 0.5
    return save_maps(path, maps, brain.maps_meta())


@pytest.mark.parametrize("reach", ["none", "zeros"], ids=["gain map only", "reach map of zeros"])
@pytest.mark.parametrize("command", ["reach", "sequence", "obstacle"])
def test_maps_without_a_learned_reach_map_are_refused_before_any_rig(tmp_path, capsys, monkeypatch, command, reach):
    import experiments.cli

    def no_rig(*args, **kwargs):
        raise AssertionError("a rig was started")

    monkeypatch.setattr(experiments.cli, "_brain_rig", no_rig)
    maps = _maps_file(tmp_path / "m.npz", reach)
    targets = tmp_path / "t.json"
    targets.write_text(json.dumps([{"x": 0.6, "y": 0.0}]))
    extra = {"reach": ["--targets", str(targets)], "sequence": ["--scene", "three"], "obstacle": []}[command]
    report = tmp_path / "new" / "r.json"
    err = _fails([command, "--maps", str(maps), *extra, "--report", str(report), "--in-process"], capsys)
    assert "holds no learned gaze -> hand map" in err, err
    assert not report.parent.exists()  # refused before the report's folder is made


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["reach", "--maps", "m.npz", "--targets", "t.json", "--report", "m.npz"], "--report: {}/m.npz is also --maps"),
        (["reach", "--maps", "m.npz", "--targets", "t.json", "--report", "t.json"], "is also --targets"),
        (["sequence", "--maps", "m.npz", "--scene", "three", "--report", "m.npz"], "is also --maps"),
        (["obstacle", "--maps", "m.npz", "--report", "m.npz"], "is also --maps"),
        (["learn", "--gains", "m.npz", "--out", "o.npz", "--report", "m.npz"], "--report: {}/m.npz is also --gains"),
        (["learn", "--out", "new.npz", "--report", "new.npz"], "--report: {}/new.npz is also --out"),
        (["learn", "--out", "o2", "--report", "o2/r.json"], "--out: o2 is a file, but --report {}/o2/r.json would"),
        (["learn-look", "--out", "llx", "--report", "llx"], "--out: {}/llx is also --report"),
        (["learn-look", "--out", "ll", "--report", "ll/gains.npz"], "is also --report"),
        (
            ["sequence", "--maps", "m.npz", "--scene", "three", "--report", "{}/body/scenes/three.json"],
            "is also --scene",
        ),
        (["reach", "--maps", "m.npz", "--targets", "t.json", "--report", "loop"], "--report: loop: Symlink loop"),
    ],
)
def test_outputs_that_would_overwrite_an_input_or_each_other_are_refused(tmp_path, capsys, monkeypatch, argv, expected):
    """Each of these used to run and then write its report over the maps it read (or the targets), or fail at the
    end, when the report or the maps were written into a folder another output had made."""
    import experiments.cli

    def no_rig(*args, **kwargs):
        raise AssertionError("a rig was started")

    monkeypatch.setattr(experiments.cli, "_brain_rig", no_rig)
    monkeypatch.setattr(experiments.cli, "make_rig", no_rig)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "m.npz").write_bytes(b"the maps")
    (tmp_path / "t.json").write_text(json.dumps([{"x": 0.6, "y": 0.0}]))
    (tmp_path / "loop").symlink_to("loop")
    repo = Path(__file__).resolve().parents[2]
    shipped = (repo / "body" / "scenes" / "three.json").read_bytes()
    err = _fails([*(a.format(repo) for a in argv), "--in-process"], capsys)
    assert expected.format(tmp_path.resolve()) in err, err
    assert (tmp_path / "m.npz").read_bytes() == b"the maps"
    assert json.loads((tmp_path / "t.json").read_text()) == [{"x": 0.6, "y": 0.0}]
    assert (repo / "body" / "scenes" / "three.json").read_bytes() == shipped
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop", "m.npz", "t.json"]  # no folder made for a refused run


class Started(Exception):
    """Raised where a rig would start (``no_rig``): what a command does before that is done."""


def no_rig(monkeypatch) -> None:
    import experiments.cli

    def rig(*args, **kwargs):
        raise Started

    monkeypatch.setattr(experiments.cli, "_brain_rig", rig)


def test_learn_may_write_its_maps_over_the_gains_it_read(tmp_path, capsys, monkeypatch):
    """Relearning in place: the gains are read when the rig starts and the maps replaced atomically at the end."""
    no_rig(monkeypatch)
    maps = _maps_file(tmp_path / "m.npz", "learned")
    with pytest.raises(Started):
        main(["learn", "--gains", str(maps), "--out", str(maps), "--report", str(tmp_path / "r.json"), "--in-process"])


def test_a_report_that_cannot_replace_its_target_leaves_no_temporary_file(tmp_path):
    from experiments.cli import write_json

    path = tmp_path / "r.json"
    path.mkdir()  # the rename over it fails (it used to leave .r.json.tmp behind)
    with pytest.raises(OSError):
        write_json(path, {"n": 1})
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"] and path.is_dir()


def test_a_colour_is_taken_in_any_case_as_scenes_take_it(tmp_path, capsys):
    # Past the colour check, which refused "RED" before: the missing targets file is the first complaint.
    argv = ["reach", "--colour", "RED", "--maps", "m.npz", "--targets", str(tmp_path / "none.json")]
    err = _fails([*argv, "--report", str(tmp_path / "r.json")], capsys)
    assert "--targets" in err and "--colour" not in err, err


@pytest.mark.parametrize(
    ("objects", "expected"),
    [
        # four touching 30 cm boxes over the whole workspace: no place for the ball
        (
            [
                {"name": f"b{i}", "colour": "blue", "shape": "box", "size": 0.30, "position": p}
                for i, p in enumerate([[0.45, -0.15], [0.45, 0.15], [0.75, -0.15], [0.75, 0.15]])
            ],
            "--scene: no place in the workspace clear of the scene's 4 objects",
        ),
        (
            [{"name": "target", "colour": "blue", "shape": "sphere", "size": 0.05, "position": [0.6, 0.0]}],
            "--scene: the name 'target' is learn-look's own object",
        ),
    ],
)
def test_learn_look_refuses_a_scene_it_cannot_place_its_ball_in(tmp_path, capsys, objects, expected):
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({"objects": objects}))
    argv = ["learn-look", "--scene", str(scene), "--out", str(tmp_path / "o"), "--report", str(tmp_path / "r.json")]
    err = _fails([*argv, "--in-process"], capsys)
    assert expected in err, err
    assert not (tmp_path / "o").exists()


def test_a_figure_written_beside_the_report_must_not_be_an_input(tmp_path, capsys):
    """``reach --report r.json`` also writes ``r_errors.png``: an input of that name was overwritten silently."""
    targets = tmp_path / "t.json"
    targets.write_text('[{"x": 0.6, "y": 0.1}]')
    maps = tmp_path / "col_errors.png"
    maps.write_bytes(b"maps")
    argv = ["reach", "--maps", str(maps), "--targets", str(targets), "--report", str(tmp_path / "col.json")]
    assert f"--report's errors figure: {maps} is also --maps" in _fails(argv, capsys)
    argv = ["reach", "--maps", "m.npz", "--targets", str(targets), "--report", str(tmp_path / "t.json")]
    assert "is also --targets" in _fails(argv, capsys)
    scene = tmp_path / "look" / "gain_map.png"
    scene.parent.mkdir()
    scene.write_text('{"objects": []}')
    argv = ["learn-look", "--out", str(scene.parent), "--report", str(tmp_path / "l.json"), "--scene", str(scene)]
    assert f"--out's gain_map.png: {scene} is also --scene" in _fails(argv, capsys)
    assert maps.read_bytes() == b"maps" and scene.read_text() == '{"objects": []}'


def test_a_report_that_is_a_folder_or_empty_is_named_as_such(tmp_path, capsys):
    targets = tmp_path / "t.json"
    targets.write_text('[{"x": 0.6, "y": 0.1}]')
    argv = ["reach", "--maps", "m.npz", "--targets", str(targets), "--report", str(tmp_path)]
    assert f"--report: {tmp_path} is a folder, not a file" in _fails(argv, capsys)
    argv = ["reach", "--maps", "m.npz", "--targets", str(targets), "--report", ""]
    assert "argument --report: expected a path, got an empty one" in _fails(argv, capsys)


def test_reach_warns_of_targets_outside_the_learned_workspace(tmp_path, capsys, monkeypatch):
    no_rig(monkeypatch)
    targets = tmp_path / "t.json"
    targets.write_text('[{"x": 1.0, "y": 0.5}, {"x": 0.6, "y": 0.0}, {"x": 0.3, "y": -0.1}]')
    maps = _maps_file(tmp_path / "m.npz", "learned")
    with pytest.raises(Started):
        main(["reach", "--maps", str(maps), "--targets", str(targets), "--report", str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert "warning: 2 target(s) outside the workspace the maps were learned over" in err
    assert "(1, 0.5), (0.3, -0.1); expect them missed" in err
