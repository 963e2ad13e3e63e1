"""``lookreach scene render`` writes the two pictures; a bad scene is a clean CLI error."""

from __future__ import annotations

import cv2
import pytest

from lookreach.cli import main


def test_scene_render_writes_camera_and_overview(tmp_path):
    assert main(["scene", "render", "--scene", "three", "--out", str(tmp_path)]) == 0
    cam = cv2.imread(str(tmp_path / "camera.png"))
    over = cv2.imread(str(tmp_path / "overview.png"))
    assert cam is not None and cam.shape == (240, 320, 3)
    assert over is not None and over.shape[0] >= 240 and over.std() > 10


def test_scene_render_bad_scene_is_a_cli_error(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"objects": [{"name": "x", "colour": "red", "shape": "sphere", "size": 0.05, "position": [9, 0]}]}')
    with pytest.raises(SystemExit) as exit_info:
        main(["scene", "render", "--scene", str(bad), "--out", str(tmp_path / "o")])
    assert exit_info.value.code == 2
    assert "objects[0].position" in capsys.readouterr().err


def test_scene_render_refuses_to_write_over_its_scene_or_to_look_behind_the_camera(tmp_path, capsys):
    scene = tmp_path / "camera.png"
    scene.write_text('{"objects": []}')
    with pytest.raises(SystemExit) as exc:
        main(["scene", "render", "--scene", str(scene), "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert f"--out's camera.png: {scene} is also --scene" in capsys.readouterr().err
    assert scene.read_text() == '{"objects": []}'
    with pytest.raises(SystemExit) as exc:
        main(["scene", "render", "--out", str(tmp_path / "r"), "--look-at", "-1", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--look-at [-1.0, 0.0]: " in err and "behind the camera" in err
