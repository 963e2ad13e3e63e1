"""``lookreach learn-look`` end to end: brain and body as two processes over Zenoh on loopback."""

from __future__ import annotations

import json
import math
import subprocess
import sys

from brain.maps import load_maps


def test_learn_look_over_the_bus_writes_report_figures_and_gain_map(tmp_path):
    out = tmp_path / "looking"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "lookreach",
            "learn-look",
            "--saccades",
            "3",
            "--seed",
            "2",
            "--report",
            str(out / "report.json"),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["n"] == 3
    for s in report["saccades"]:
        assert math.isfinite(s["error_deg"]) and s["error_px"] >= 0
        assert 0.40 <= s["target"]["x"] <= 0.80 and -0.30 <= s["target"]["y"] <= 0.30
    maps, meta = load_maps(out / "gains.npz")
    assert maps["gain_map"].shape[:2] == (2, 5)  # pan, tilt from x, y, x^2, xy, y^2 (brain.gain_map)
    for name in ("saccade_errors.png", "gain_map.png", "saccade_profile.png"):
        assert (out / name).stat().st_size > 10_000


def test_learn_look_rejects_bad_arguments_with_a_clear_message(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "lookreach",
            "learn-look",
            "--saccades",
            "0",
            "--report",
            str(tmp_path / "r.json"),
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "--saccades" in proc.stderr and "a number of saccades in 1..100,000" in proc.stderr
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "lookreach",
            "learn-look",
            "--colour",
            "magenta",
            "--report",
            str(tmp_path / "r.json"),
            "--out",
            str(tmp_path),
            "--in-process",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "--colour" in proc.stderr and "unknown colour 'magenta'" in proc.stderr
