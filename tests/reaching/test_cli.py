"""The reaching commands reject bad arguments with a message (exit status 2), before any robot is started."""

from __future__ import annotations

import json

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
