"""The demo's parts that need no robot: the reaching test grid, merged reports, checks, figures, the index page, and
the bench's loop figures (``demo.wall`` from the demo's timing file, the loop's realtime factor in process)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from body import load_scene
from brain.reaching import grid_goals
from experiments import reach_figures
from lookreach import demo
from lookreach.cli import main


def _reach_report(targets, errors, reached=None):
    rows = []
    for i, ((x, y), e) in enumerate(zip(targets, errors, strict=True)):
        rows.append(
            {
                "index": i,
                "target": {"x": x, "y": y},
                "reached": True if reached is None else reached[i],
                "hand": [x + e, y],
                "error_m": e,
                "gaze_on_table": [x - e / 2, y + e / 2],
                "time_s": 2.0,
            }
        )
    return {"config": {"targets": [list(t) for t in targets]}, "targets": rows}


def test_offset_grid_lies_between_the_learning_nodes_inside_the_workspace():
    targets = demo.offset_grid(0.05)
    assert len(targets) == 96 >= 40
    nodes = np.array(grid_goals(0.10))
    pts = np.array(targets)
    assert np.all((pts[:, 0] > 0.40) & (pts[:, 0] < 0.80) & (pts[:, 1] > -0.30) & (pts[:, 1] < 0.30))
    nearest = np.min(np.hypot(*(pts[:, None, :] - nodes[None]).transpose(2, 0, 1)), axis=1)
    assert np.allclose(nearest, np.hypot(0.025, 0.025))  # every target at the centre of a 5 cm cell, off the nodes
    assert len(set(targets)) == len(targets)
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert steps.max() <= 0.05 + 1e-9  # serpentine: consecutive reaches are neighbours


def test_merged_reach_report_counts_all_parts():
    t = demo.offset_grid(0.05)[:6]
    a = _reach_report(t[:3], [0.01, 0.03, 0.06])
    b = _reach_report(t[3:], [0.02, 0.5, 0.015], reached=[True, False, True])
    merged = demo._merge_reach([a, b])
    s = merged["summary"]
    assert [r["index"] for r in merged["targets"]] == list(range(6))
    assert s["n"] == 6 and s["reached"] == 5
    assert s["max_error_m"] == pytest.approx(0.06)
    assert s["mean_error_m"] == pytest.approx(np.mean([0.01, 0.03, 0.06, 0.02, 0.015]))
    assert s["within_5cm"] == 4 and s["within_2cm"] == 2


def test_checks_follow_the_issue():
    objects = {"a": 3, "b": 3, "c": 3}
    good = {
        "learn": {"n": 35, "acts_in_order": 35},
        "reach": {"n": 96, "reached": 96, "mean_error_m": 0.015, "max_error_m": 0.045},
        "sequence_three": {"n": 9, "per_object": objects, "max_error_m": 0.03},
        "sequence_arc": {"n": 9, "per_object": {f"arc_{i}": 1 for i in range(9)}, "max_error_m": 0.04},
    }
    assert demo._checks(good)["obstacle: hand keeps clear and reaches"] is None  # not run: never "met"
    good["obstacle"] = {"min_clearance_m": 0.012, "reached": True, "error_m": 0.03}
    checks = demo._checks(good)
    assert all(checks.values()) and len(checks) == 7
    good["learn"]["acts_fixated"] = 35  # a summary that measured the fixations gets their check too
    checks = demo._checks(good)
    assert all(checks.values()) and len(checks) == 8
    bad = json.loads(json.dumps(good))
    bad["learn"]["acts_in_order"] = 34
    bad["learn"]["acts_fixated"] = 34
    bad["reach"]["mean_error_m"] = 0.025
    bad["sequence_three"]["per_object"] = {"a": 5, "b": 4, "c": 0}
    bad["sequence_arc"]["max_error_m"] = 0.06
    bad["obstacle"]["min_clearance_m"] = -0.004  # the hand touched the post
    checks = demo._checks(bad)
    assert not checks["every learning act in the paper's order"]
    assert not checks["every learning act fixated its hand"]
    assert not checks["reach mean error < 2 cm"] and checks["reach max error < 5 cm"]
    assert not checks["three: each object reached 3 times, error < 5 cm"]
    assert not checks["arc: all nine targets reached, error < 5 cm"]
    assert not checks["obstacle: hand keeps clear and reaches"]
    for change in ({"error_m": 0.06}, {"reached": False}):  # clear of the post, but not at the target
        assert not demo._checks({"obstacle": {**good["obstacle"], **change}})["obstacle: hand keeps clear and reaches"]


def test_reach_figures_draw_error_map_precision_and_sequence(tmp_path):
    t = demo.offset_grid(0.10)
    rng = np.random.default_rng(0)
    report = _reach_report(t, list(rng.uniform(0, 0.06, len(t))), reached=[i != 3 for i in range(len(t))])
    report["summary"] = demo._merge_reach([report])["summary"]
    assert reach_figures.error_map(report, tmp_path / "map.png", grid_goals(0.10)).stat().st_size > 10_000
    assert reach_figures.precision_scatter(report, tmp_path / "prec.png").stat().st_size > 10_000
    objects = list(load_scene("three").objects)
    seq = {
        "reaches": [
            {
                "index": i,
                "hand": list(o.position),
                "nearest": o.name,
                "error_m": 0.01,
                "gaze_on_table": None if i == 1 else list(o.position),
            }
            for i, o in enumerate(objects * 3)
        ],
        "summary": {"n": 9, "per_object": {o.name: 3 for o in objects}},
    }
    assert reach_figures.sequence(seq, objects, tmp_path / "seq.png").stat().st_size > 10_000


def test_index_links_every_figure_and_states_the_numbers(tmp_path):
    (tmp_path / "reaching").mkdir()
    for name in ("reaching/reach_error_map.png", "field_regimes.png"):
        (tmp_path / name).write_bytes(b"\x89PNG")
    (tmp_path / "reaching" / "reach.json").write_text("{}")
    summary = {
        "reach": {
            "n": 96,
            "reached": 95,
            "mean_error_m": 0.021,
            "max_error_m": 0.049,
            "within_5cm": 95,
            "within_2cm": 50,
        },
        "obstacle": {
            "min_clearance_m": 0.017,
            "control_min_clearance_m": -0.047,
            "reached": True,
            "error_m": 0.021,
            "time_s": 3.8,
        },
        "failures": {"sequence_arc": "RigError: no telemetry"},
        "checks": {
            "reach mean error < 2 cm": False,
            "obstacle: hand keeps clear and reaches": True,
            "arc: all nine targets reached, error < 5 cm": None,
        },
    }
    timing = {
        "wall_s": 612.0,
        "stages_s": {"learn": 100.0},
        "cpus": 2,
        "load_average_start": [3.0, 2.0, 1.0],
        "rig": "bus",
    }
    demo._write_index(tmp_path, summary, timing)
    page = (tmp_path / "index.html").read_text()
    for text in (
        'src="reaching/reach_error_map.png"',
        'href="reaching/reach.json"',
        "95/96 reached",
        "mean 2.1 cm",
        "min clearance 1.7 cm with the post declared, -4.7 cm without",
        "error 2.1 cm",
        "FAILED: sequence_arc",
        "612 s",
        "NOT met",
        "not run",
        ">met<",
    ):
        assert text in page, text


def test_demo_rejects_bad_sizes_before_any_robot_starts(tmp_path, capsys):
    for argv in (["--test-grid", "0"], ["--learn-grid", "2"], ["--jobs", "0"], ["--sequence-reaches", "0"]):
        with pytest.raises(SystemExit) as exc:
            main(["demo", "--out", str(tmp_path), *argv])
        assert exc.value.code == 2
        assert argv[0] in capsys.readouterr().err
    assert not (tmp_path / "demo_timing.json").exists()


def test_bench_reports_the_demo_timing_with_its_source(tmp_path, monkeypatch):
    from benchmarks import loop

    path = tmp_path / "demo_timing.json"
    monkeypatch.setenv("LOOKREACH_DEMO_TIMING", str(path))
    assert loop.demo_wall() is None  # no demo run yet: the figure is left out, not invented
    path.write_text(
        json.dumps(
            {
                "wall_s": 431.5,
                "date": "2026-12-14T05:00:00+00:00",
                "gains_reused": False,
                "stages_s": {"learn": 120.0},
                "cpus": 2,
                "load_average_start": [2.0, 2.0, 2.0],
            }
        )
    )
    fig = loop.demo_wall().as_dict()
    assert fig["median"] == 431.5 and fig["unit"] == "s" and fig["n"] == 1 and fig["target"] == 180.0
    assert fig["source"]["file"] == str(path) and fig["source"]["date"].startswith("2026-12-14")
    assert fig["source"]["gains_reused"] is False


def test_loop_factor_of_the_in_process_rig_is_simulated_over_wall_seconds():
    from benchmarks import loop
    from brain.controller import Brain, BrainConfig
    from experiments.rig import InProcessRig

    factors = loop._rig_factors(InProcessRig(Brain(BrainConfig(seed=0))), chunks=1)
    assert factors.shape == (1,) and math.isfinite(factors[0]) and factors[0] > 0
    fig = loop.RateFigure(median=2.0, unit="sim s / wall s", n=1, target=5.0, baseline="b", baseline_median=1.0)
    d = fig.as_dict()
    assert d["better"] == "higher" and d["speedup_vs_baseline"] == 2.0


def test_only_a_gain_map_the_brain_can_load_is_reused(tmp_path):
    from body import Body, BodyConfig
    from brain.controller import Brain, BrainConfig

    gains = tmp_path / "gains.npz"
    brain = Brain(BrainConfig(seed=0))
    brain.step(Body(BodyConfig()).reset())  # one camera image: the naive map can be saved, enough for the check
    brain.save_maps(gains)
    assert demo._usable_gains(gains)
    assert not demo._usable_gains(tmp_path / "missing.npz")
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not a maps file")
    assert not demo._usable_gains(broken)


def _obstacle_run(path, declare: bool) -> dict:
    from experiments.obstacle import ObstacleConfig, clearances

    cfg = ObstacleConfig()
    path = np.asarray(path, float)
    clear = clearances(path, cfg.obstacle, cfg.radius, 0.04)
    k = int(np.argmin(clear))
    return {
        "declared": declare,
        "reached": True,
        "time_s": 3.0,
        "steps": len(path),
        "start": path[0].tolist(),
        "hand": path[-1].tolist(),
        "error_m": float(np.hypot(*(path[-1] - cfg.target))),
        "hand_target_m": path[-1].tolist(),
        "min_clearance_m": float(clear[k]),
        "closest_point": path[k].tolist(),
        "path": path.tolist(),
    }


def test_the_obstacle_runs_become_a_report_a_figure_and_a_check(tmp_path):
    from experiments.obstacle import ObstacleConfig

    cfg = ObstacleConfig()
    s = np.linspace(0.0, 1.0, 60)[:, None]
    straight = np.asarray(cfg.start) + s * (np.subtract(cfg.target, cfg.start))
    around = straight + np.sin(np.pi * s) * np.array([-0.12, 0.0])  # bulges away from the post, towards the robot
    t = demo.offset_grid(0.10)[:2]
    runs = {
        "n_parts": 1,
        "results": {
            "reach0": _reach_report(t, [0.01, 0.02]),
            "obstacle_declared": _obstacle_run(around, True),
            "obstacle_control": _obstacle_run(straight, False),
        },
    }
    summary, failures = demo._reach_outputs(runs, tmp_path, 0.10, {})
    assert not failures
    ob = summary["obstacle"]
    assert ob["control_min_clearance_m"] < 0.0 < ob["min_clearance_m"] and ob["straight_line_hits"]
    assert demo._checks(summary)["obstacle: hand keeps clear and reaches"] is True
    report = json.loads((tmp_path / "obstacle.json").read_text())
    assert report["with_obstacle"]["declared"] and not report["without_obstacle"]["declared"]
    assert (tmp_path / "obstacle_paths.png").stat().st_size > 10_000
    runs["results"]["obstacle_control"] = {"error": "RigError: no telemetry"}
    summary, failures = demo._reach_outputs(runs, tmp_path, 0.10, {})
    assert "obstacle" not in summary and failures == {"obstacle_control": "RigError: no telemetry"}
    assert demo._checks(summary)["obstacle: hand keeps clear and reaches"] is None


def test_default_jobs_is_one_run_per_two_cores(monkeypatch):
    from lookreach import demo

    assert [demo.default_jobs(n) for n in (1, 2, 3, 4, 8, 64)] == [1, 1, 1, 2, 4, demo.MAX_JOBS]
    monkeypatch.setattr(demo.os, "sched_getaffinity", lambda _pid: {0, 1, 2, 3, 4, 5}, raising=False)
    assert demo.default_jobs() == 3  # the cores this process may use, not the machine's count
