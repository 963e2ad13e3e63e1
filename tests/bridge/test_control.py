"""Experiment control over queryables: scene edits on the body, mode and learned maps on the brain."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
import rostypes
from conftest import free_port, real_body_available, wait_until

from bridge import keys
from bridge.control import ControlError, parse_request, request

KEYS = keys.Keys("caren")


def _ask(probe, suffix: str, payload: dict | None = None) -> dict:
    return request(probe.session, KEYS.sub(suffix), payload, timeout=5.0)


def _changed(a: np.ndarray, b: np.ndarray) -> int:
    """Pixels that differ clearly (by more than 30 levels in a channel)."""
    return int((np.abs(a - b).max(axis=2) > 30).sum())


def _new_object(name: str, x: float, y: float) -> dict:
    if real_body_available():
        return {"name": name, "colour": "yellow", "shape": "sphere", "size": 0.05, "position": [x, y]}
    return {"name": name, "x": x, "y": y, "color": "yellow"}


def test_scene_edits_change_what_the_camera_sees(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    images = probe.record(KEYS.image, rostypes.decode("sensor_msgs/msg/Image"))
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep", controller="idle")
    wait_until(lambda: len(images) > 3, 30, "images", [body, brain])

    def frame() -> np.ndarray:
        n = len(images)
        wait_until(lambda: len(images) > n + 2, 5, "new frames", [body])  # frames taken after the edit
        m = images[-1][1]
        return np.asarray(m.data, dtype=np.int16).reshape(m.height, m.width, 3)

    before = _ask(probe, keys.CONTROL_SCENE_LIST)["objects"]
    img0 = frame()
    added = _ask(probe, keys.CONTROL_SCENE_ADD, {"object": _new_object("probe_ball", 0.6, 0.05)})
    assert added == {"ok": True, "name": "probe_ball"}
    names = [o["name"] for o in _ask(probe, keys.CONTROL_SCENE_LIST)["objects"]]
    assert names == [o["name"] for o in before] + ["probe_ball"]
    img1 = frame()
    shown = _changed(img1, img0)
    assert shown >= 30, f"an added object in view must show in the image ({shown} pixels changed)"

    moved = _ask(probe, keys.CONTROL_SCENE_MOVE, {"name": "probe_ball", "x": 0.5, "y": -0.05})
    assert moved["ok"] and (moved["x"], moved["y"]) == (0.5, -0.05)
    obj = next(o for o in _ask(probe, keys.CONTROL_SCENE_LIST)["objects"] if o["name"] == "probe_ball")
    assert obj.get("position", [obj.get("x"), obj.get("y")]) == [0.5, -0.05]
    img2 = frame()
    assert _changed(img2, img1) >= 30

    assert _ask(probe, keys.CONTROL_SCENE_REMOVE, {"name": "probe_ball"})["ok"]
    assert [o["name"] for o in _ask(probe, keys.CONTROL_SCENE_LIST)["objects"]] == [o["name"] for o in before]
    # (the arm of the real body may still settle by a hair, so "restored" means: far fewer changes than the object made)
    assert _changed(frame(), img0) < shown / 5, "removing the object restores the original view"

    with pytest.raises(ControlError, match="probe_ball"):
        _ask(probe, keys.CONTROL_SCENE_REMOVE, {"name": "probe_ball"})
    with pytest.raises(ControlError, match="finite number"):
        _ask(probe, keys.CONTROL_SCENE_MOVE, {"name": before[0]["name"], "x": "far", "y": 0.0})
    # Fields a request does not take are refused, and the request changes nothing (they used to be ignored).
    with pytest.raises(ControlError, match=r"unknown field 'z' \(this request takes 'name', 'x', 'y'\)"):
        _ask(probe, keys.CONTROL_SCENE_MOVE, {"name": before[0]["name"], "x": 0.5, "y": 0.0, "z": 1.0})
    with pytest.raises(ControlError, match="unknown field 'bogus' beside 'object'"):
        _ask(probe, keys.CONTROL_SCENE_ADD, {"object": _new_object("probe_ball", 0.6, 0.05), "bogus": 1})
    assert [o["name"] for o in _ask(probe, keys.CONTROL_SCENE_LIST)["objects"]] == [o["name"] for o in before]
    if real_body_available():
        with pytest.raises(ControlError, match="at most 64 characters"):
            _ask(probe, keys.CONTROL_SCENE_ADD, {"object": _new_object("b" * 100_000, 0.6, 0.05)})
        with pytest.raises(ControlError, match="table"):
            _ask(probe, keys.CONTROL_SCENE_ADD, {"object": _new_object("off", 5.0, 0.0)})
        # into an object already there (adding, or moving one onto another): refused, the scene as it was
        x, y = before[0]["position"]
        with pytest.raises(ControlError, match=f"would reach .* into '{before[0]['name']}'"):
            _ask(probe, keys.CONTROL_SCENE_ADD, {"object": _new_object("inside", x, y)})
        if len(before) > 1:
            with pytest.raises(ControlError, match="objects may touch, not intersect"):
                _ask(probe, keys.CONTROL_SCENE_MOVE, {"name": before[1]["name"], "x": x, "y": y})
        assert _ask(probe, keys.CONTROL_SCENE_LIST)["objects"] == before
    status = _ask(probe, keys.CONTROL_BODY_STATUS)
    assert status["mode"] == "lockstep" and status["brain_present"] is True and status["steps"] > 0
    assert body.alive() and brain.alive()


def test_brain_mode_and_maps_call_the_controller_hooks(procs, probe_factory, tmp_path):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    telemetry = probe.record(KEYS.telemetry, lambda raw: json.loads(rostypes.decode("std_msgs/msg/String")(raw).data))
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")
    wait_until(lambda: len(telemetry) > 3, 30, "telemetry", [body, brain])

    assert _ask(probe, keys.CONTROL_BRAIN_MODE) == {"ok": True, "mode": "idle"}
    assert telemetry[-1][1]["gates"]["learn"] == 0.0
    assert _ask(probe, keys.CONTROL_BRAIN_MODE, {"mode": "learn"}) == {"ok": True, "mode": "learn"}
    # Telemetry rides a low-priority lane: messages from before the switch may still arrive after the reply.
    wait_until(
        lambda: (d := telemetry[-1][1])["mode"] == "learn" and d["gates"]["learn"] == 1.0,
        5,
        "telemetry of learn mode after the switch",
        [brain],
    )

    saved = tmp_path / "maps.json"
    reply = _ask(probe, keys.CONTROL_BRAIN_SAVE, {"path": str(saved)})
    assert reply["ok"] and json.loads(saved.read_text()) == {"w": [1.0, 2.0]}
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"w": [3.0], "v": [4.0]}))
    assert _ask(probe, keys.CONTROL_BRAIN_LOAD, {"path": str(other)})["result"] == {"entries": 2}
    _ask(probe, keys.CONTROL_BRAIN_SAVE, {"path": str(saved)})
    assert json.loads(saved.read_text()) == {"w": [3.0], "v": [4.0]}

    with pytest.raises(ControlError, match="mode must be one of"):
        _ask(probe, keys.CONTROL_BRAIN_MODE, {"mode": "dance"})
    # A file the hook cannot read is the request's fault (counted as bad_request, no traceback in the log).
    with pytest.raises(ControlError, match=r"load_maps .*missing.json: \[Errno 2\] No such file"):
        _ask(probe, keys.CONTROL_BRAIN_LOAD, {"path": str(tmp_path / "missing.json")})
    with pytest.raises(ControlError, match="path"):
        _ask(probe, keys.CONTROL_BRAIN_SAVE, {})
    # A misspelt field is refused, not ignored: nothing is saved.
    with pytest.raises(ControlError, match=r"unknown field 'pth' \(this request takes 'path'\)"):
        _ask(probe, keys.CONTROL_BRAIN_SAVE, {"path": str(tmp_path / "typo.json"), "pth": "x"})
    assert not (tmp_path / "typo.json").exists()
    with pytest.raises(ControlError, match="unknown field 'bogus'"):
        _ask(probe, keys.CONTROL_BRAIN_MODE, {"mode": "reach", "bogus": 1})
    status = _ask(probe, keys.CONTROL_BRAIN_STATUS)
    assert status["controller_mode"] == "learn" and status["paused"] is False and status["body_present"] is True
    time.sleep(0.1)
    assert body.alive() and brain.alive()


def test_hooks_the_controller_lacks_are_refused(procs, probe_factory, tmp_path):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    brain = procs.brain(brain_port, body_port, "lockstep", controller="idle")
    wait_until(lambda: _try_status(probe), 30, "the brain", [brain])
    with pytest.raises(ControlError, match="does not support save_maps"):
        _ask(probe, keys.CONTROL_BRAIN_SAVE, {"path": str(tmp_path / "x.json")})
    assert brain.alive()


def _try_status(probe) -> bool:
    try:
        return _ask(probe, keys.CONTROL_BRAIN_STATUS)["ok"]
    except ControlError:
        return False


def test_a_request_nested_too_deeply_is_a_bad_request_not_a_crash():
    with pytest.raises(ControlError, match="request is not JSON: nested too deeply"):
        parse_request(b'{"mode": ' + b"[" * 100_000 + b"]" * 100_000 + b"}")
    assert parse_request(b'{"mode": "reach"}') == {"mode": "reach"}


@pytest.mark.parametrize("cue", [b"1e999", b"true", b'"red"', b"1" + b"0" * 400, b"400", b"-1", b"1e308"])
def test_a_mode_request_whose_cue_is_no_finite_hue_is_refused_and_changes_nothing(cue):
    """Such a cue used to reach Brain.set_mode, which had switched the mode before it failed on the hue."""
    from brain.controller import Brain, BrainConfig
    from bridge.brain_node import BrainNode, BrainNodeConfig
    from bridge.session import SessionConfig

    node = BrainNode(Brain(BrainConfig()), BrainNodeConfig(), SessionConfig())  # the handler alone: no session opens
    with pytest.raises(ControlError, match="'cue_hue' must be a hue in 0..360 deg or null"):
        node._ctl_mode(parse_request(b'{"mode": "reach", "cue_hue": ' + cue + b"}"))
    assert node.controller.mode == "idle" and node.controller.cue is None
    assert node._ctl_mode(parse_request(b'{"mode": "reach", "cue_hue": 0}'))["mode"] == "reach"
    assert node.controller.cue == 0


def test_brain_set_mode_checks_the_cue_before_it_switches():
    from brain.controller import Brain, BrainConfig

    brain = Brain(BrainConfig())
    for bad in (float("nan"), float("inf"), 10**400, True, "red", 400.0, -0.5):
        with pytest.raises(ValueError, match="cue_hue must be a hue in 0..360 deg"):
            brain.set_mode("reach", bad)
        assert brain.mode == "idle" and brain.cue is None
