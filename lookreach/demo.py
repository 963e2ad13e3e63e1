"""``lookreach demo``: the main job of ``make demo``.

1. The three regimes every module of the brain is made of (detection, selection, working memory), as space-time plots
   of 1-D fields: ``OUT/field_regimes.png`` and the measured peak counts in ``OUT/field_regimes.json``.
2. Learning to look (``lookreach learn-look``): saccade gain adaptation from naive gains, ``OUT/looking/``. Skipped
   when ``OUT/looking/gains.npz`` already holds a readable gain map (it is reused; ``--relearn-look`` forces a run).
3. Look-and-learn over the paper's 10 cm grid (``lookreach learn --gains``): ``OUT/reaching/maps.npz``,
   ``learn.json``, the intention-node time course (Fig. 7) and the map tiles (Fig. 5).
4. With the learned maps, ``--jobs`` robot runs at a time (default :func:`default_jobs`: one per two cores): reaching
   on a 5 cm test grid offset by half a cell from the learning nodes (96 targets in the workspace, all between nodes;
   split into ``--jobs`` parts, each with its own brain and body, each target reached from the initial posture), and
   the two autonomous sequences (scenes ``three`` and ``arc``, Fig. 9). Reports and figures (error map, Fig. 6;
   precision scatter, Fig. 8; sequences, Fig. 9) in ``OUT/reaching/``.
5. The obstacle run (``lookreach obstacle``, experiments/obstacle.py), among the runs of 4.: a grey post on the
   straight path from the hand's start to a red target, declared to the brain, and the same run without the
   declaration as the control (each with its own brain and body, same seed): ``OUT/reaching/obstacle.json`` and the
   top view of both paths, ``OUT/reaching/obstacle_paths.png``.
6. ``OUT/summary.json`` (the numbers), ``OUT/demo_timing.json`` (wall time, total and per stage, load; read by
   ``lookreach bench`` as ``demo.wall``) and ``OUT/index.html``.

Every robot stage runs brain and body as two processes over the bus in lockstep (``experiments.rig.BusRig``), as the
experiment commands do; ``--in-process`` runs them in this process instead (then the stages run one after another).
"""

from __future__ import annotations

import argparse
import datetime
import html
import json
import os
import subprocess
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from brain.dnf import Architecture, Field, GaussInput, Kernel, Simulator
from experiments import LEARN_LOOK_SACCADES, MAX_REACHES, MAX_SACCADES
from lookreach.argtypes import count, path_arg, positive_float, seed

N = 100
REGIMES = {
    # name: (field parameters, stimuli (amplitude, centre), seconds on, seconds off)
    "detection": (dict(h=-5.0, kernel=Kernel.mexican_hat(4.0, 3.0, 1.5, 6.0)), [(6.0, 40.0)], 2.0, 2.0),
    "selection": (
        dict(h=-5.0, kernel=Kernel.gauss(15.0, 3.0), global_inhibition=-1.0, noise=0.1),
        [(6.0, 30.0), (6.0, 70.0)],
        2.0,
        2.0,
    ),
    "memory": (dict(h=-5.0, kernel=Kernel.mexican_hat(20.0, 3.0, 12.0, 6.0)), [(6.0, 55.0)], 2.0, 2.0),
}
WORKSPACE = ((0.40, 0.80), (-0.30, 0.30))  # x, y of base_link [m] (issue 6, the paper's workspace)
LEARN_GRID = 0.10
SEQUENCES = {"three": 9, "arc": 9}  # scene: reaches (three objects three times each; nine arc targets)
OBSTACLE_RUNS = {"obstacle_declared": True, "obstacle_control": False}  # job name: post declared to the brain


#: The most robot runs at a time: each is a brain and a body process (~0.2 GB together), and a run past one per two
#: cores only takes turns with the others; a large --jobs would start all of the demo's ~100 runs at once.
MAX_JOBS = 16


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main demonstration and write its figures and reports")
    p.add_argument("--out", type=path_arg, default=Path("results"), help="output folder (default: results)")
    p.add_argument("--seed", type=seed, default=1, help="noise seed (default: 1)")
    p.add_argument(
        "--saccades",
        type=count(MAX_SACCADES, "saccades"),
        default=LEARN_LOOK_SACCADES,
        help="saccades of the learn-look run (default: %(default)s)",
    )
    p.add_argument("--relearn-look", action="store_true", help="run learn-look even if OUT/looking/gains.npz exists")
    p.add_argument(
        "--test-grid",
        type=positive_float,
        default=0.05,
        help="spacing of the reaching test grid [m], offset by half a cell from the nodes (default 0.05)",
    )
    p.add_argument(
        "--learn-grid",
        type=positive_float,
        default=LEARN_GRID,
        help="spacing of the learning goals [m] (default 0.10: the paper's grid; larger for quick runs)",
    )
    p.add_argument(
        "--sequence-reaches",
        type=count(MAX_REACHES, "reaches"),
        default=None,
        help="reaches per sequence (default 9 each: three objects three times, nine arc targets)",
    )
    p.add_argument(
        "--jobs",
        type=count(MAX_JOBS, "runs at a time"),
        default=None,
        help="robot runs at a time after learning (default: one per two cores, at least one)",
    )
    p.add_argument("--in-process", action="store_true", help="brain and body in this process (no bus), one at a time")
    p.add_argument("--fields-only", action="store_true", help="only the field-regime figure (seconds, no robot)")
    p.set_defaults(func=_run)


def default_jobs(cpus: int | None = None) -> int:
    """Robot runs at a time: one per two usable cores, at least one and at most MAX_JOBS.

    A run over the bus keeps about two cores busy by itself: the brain integrates an observation while the body
    computes the next one (brain.controller.BrainConfig.latency). Two runs on two cores only take turns, at the cost
    of switching between four processes: on the 2-core machine the demo (gain map reused) took 149-152 s with one
    run at a time and 160-161 s with two.
    """
    if cpus is None:
        cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return min(MAX_JOBS, max(1, cpus // 2))


def _count_peaks_1d(u: np.ndarray) -> int:
    above = (u > 0).astype(int)
    return int(np.sum(np.diff(np.concatenate(([0], above))) == 1))


def simulate_regime(name: str, seed: int, dt: float = 0.01) -> tuple[np.ndarray, dict]:
    params, stimuli, t_on, t_off = REGIMES[name]
    arch = Architecture()
    arch.add(Field("u", (N,), **params))
    for i, (amp, centre) in enumerate(stimuli):
        arch.add(GaussInput(f"s{i}", (N,), amplitude=amp, center=(centre,), sigma=3.0))
        arch.connect(f"s{i}", "u")
    sim = Simulator(arch.build(dt=dt), seed=seed)
    rows = []
    for _ in range(int(round(t_on / dt))):
        sim.step()
        rows.append(sim.activation("u").copy())
    with_input = _count_peaks_1d(rows[-1])
    for i in range(len(stimuli)):
        sim.set_gauss(f"s{i}", amplitude=0.0)
    for _ in range(int(round(t_off / dt))):
        sim.step()
        rows.append(sim.activation("u").copy())
    return np.array(rows), {"peaks_with_input": with_input, "peaks_after_removal": _count_peaks_1d(rows[-1])}


def offset_grid(spacing: float = 0.05, workspace=WORKSPACE) -> list[tuple[float, float]]:
    """A grid of ``spacing`` offset by half a cell from the learning nodes, inside the workspace, serpentine (so that
    consecutive reaches are short); with 5 cm: 8 x 12 = 96 targets, each between learning nodes."""
    (x0, x1), (y0, y1) = workspace
    xs = np.arange(x0 + spacing / 2, x1 - spacing / 2 + 1e-9, spacing)
    ys = np.arange(y0 + spacing / 2, y1 - spacing / 2 + 1e-9, spacing)
    out = []
    for i, x in enumerate(xs):
        for y in ys if i % 2 == 0 else ys[::-1]:
            out.append((round(float(x), 6), round(float(y), 6)))
    return out


def _fields(out: Path, seed: int) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(REGIMES), figsize=(4.2 * len(REGIMES), 3.6), sharey=True, layout="constrained")
    summary = {}
    for ax, name in zip(axes, REGIMES, strict=True):
        rows, counts = simulate_regime(name, seed)
        summary[name] = counts
        t_on = REGIMES[name][2]
        im = ax.imshow(
            rows, aspect="auto", origin="lower", cmap="RdBu_r", vmin=-8, vmax=8, extent=(0, N, 0, rows.shape[0] * 0.01)
        )
        ax.axhline(t_on, color="k", lw=0.8, ls="--")
        ax.set_title(f"{name}: {counts['peaks_with_input']} peak(s) on, {counts['peaks_after_removal']} off")
        ax.set_xlabel("field position [cells]")
    axes[0].set_ylabel("time [s] (input removed at dashed line)")
    fig.colorbar(im, ax=axes, label="activation u")
    png = out / "field_regimes.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    (out / "field_regimes.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {png} and {out / 'field_regimes.json'}: {summary}")
    return summary


def _command(argv: list[str]) -> int:
    """One experiment command (``lookreach ...``) in this process; a user error's exit becomes its status."""
    from lookreach.cli import main as lookreach

    try:
        return lookreach(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _usable_gains(path: Path) -> bool:
    """A gain map this brain can load (a file from an older architecture is not reused: learn-look runs again)."""
    from brain.controller import Brain, BrainConfig
    from brain.maps import MapsError, load_maps

    try:
        maps, _ = load_maps(path)
        if "gain_map" not in maps:
            return False
        Brain(BrainConfig()).load_maps(path, reach=False)
    except (MapsError, ValueError) as err:
        print(f"learn-look: not reusing {path}: {err}")
        return False
    return True


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


# ---- the runs after learning (reach parts and sequences), one rig each ------------------------------------------


def _rig(in_process: bool, seed: int, maps: Path, ns: str):
    from experiments.rig import BusRig, InProcessRig

    if in_process:
        from brain.controller import Brain, BrainConfig

        brain = Brain(BrainConfig(seed=seed))
        brain.load_maps(maps)
        return InProcessRig(brain)
    return BusRig(ns=ns, seed=seed, brain_options={"maps": str(maps.resolve())})


def _reach_part(targets, in_process: bool, seed: int, maps: Path, ns: str, progress) -> dict:
    from experiments.reach import ReachConfig, run_reach

    with _rig(in_process, seed, maps, ns) as rig:
        return run_reach(rig, ReachConfig(targets=tuple(targets)), progress=progress)


def _sequence_run(scene: str, reaches: int, in_process: bool, seed: int, maps: Path, ns: str, progress) -> dict:
    from body import load_scene
    from experiments.reach import SequenceConfig, run_sequence

    objects = list(load_scene(scene).objects)
    with _rig(in_process, seed, maps, ns) as rig:
        report = run_sequence(rig, objects, SequenceConfig(reaches=reaches), progress=progress)
    report["scene"] = scene
    return report


def _obstacle_part(declare: bool, in_process: bool, seed: int, maps: Path, ns: str, progress) -> dict:
    """One of the obstacle run's two reaches (post declared or not), on its own fresh rig (same seed for both)."""
    from experiments.obstacle import ObstacleConfig, run_path

    with _rig(in_process, seed, maps, ns) as rig:
        run = run_path(rig, ObstacleConfig(), declare)
    progress(1)
    return run


def _merge_reach(parts: list[dict]) -> dict:
    """One report from the parts (the targets in order, the summary over all of them, as run_reach computes it)."""
    rows = [dict(r) for p in parts for r in p["targets"]]
    for i, r in enumerate(rows):
        r["index"] = i
    err = np.array([r["error_m"] for r in rows if r["reached"]])
    config = dict(parts[0]["config"])
    config["targets"] = [list(r["target"].values()) for r in rows]
    return {
        "experiment": "reach",
        "config": config,
        "targets": rows,
        "parts": [{"targets": len(p["targets"]), "wall_s": p.get("wall_s")} for p in parts],
        "summary": {
            "n": len(rows),
            "reached": int(err.size),
            "mean_error_m": float(err.mean()) if err.size else None,
            "max_error_m": float(err.max()) if err.size else None,
            "within_5cm": int(np.sum(err < 0.05)),
            "within_2cm": int(np.sum(err < 0.02)),
        },
    }


def _after_learning(args, maps: Path, stages: dict) -> dict:
    """Reach parts and both sequences, ``jobs`` at a time (threads: the work is in the bus processes)."""
    from tqdm import tqdm

    targets = offset_grid(args.test_grid)
    jobs = 1 if args.in_process else max(1, args.jobs)
    n_parts = max(1, min(jobs, len(targets)))
    bounds = np.linspace(0, len(targets), n_parts + 1).round().astype(int)
    work = []  # (name, units, callable(progress))
    for k in range(n_parts):
        part = targets[bounds[k] : bounds[k + 1]]
        work.append(
            (
                f"reach{k}",
                len(part),
                lambda prog, part=part, k=k: _reach_part(
                    part, args.in_process, args.seed, maps, f"caren/demo{os.getpid()}/reach{k}", prog
                ),
            )
        )
    for scene, n in _sequences(args).items():
        work.append(
            (
                f"sequence_{scene}",
                n,
                lambda prog, scene=scene, n=n: _sequence_run(
                    scene, n, args.in_process, args.seed, maps, f"caren/demo{os.getpid()}/{scene}", prog
                ),
            )
        )
    for name, declare in OBSTACLE_RUNS.items():
        work.append(
            (
                name,
                1,
                lambda prog, name=name, declare=declare: _obstacle_part(
                    declare, args.in_process, args.seed, maps, f"caren/demo{os.getpid()}/{name}", prog
                ),
            )
        )
    work.sort(key=lambda w: -w[1])  # longest first: the pool ends together
    lock = threading.Lock()
    done = {name: 0 for name, _, _ in work}
    bar = tqdm(total=sum(w[1] for w in work), desc=f"reach + sequences ({jobs} at a time)", unit="reach")

    def run(name, fn):
        def progress(n):
            with lock:
                bar.update(n - done[name])
                done[name] = n
                bar.set_postfix_str(" ".join(f"{k}:{v}" for k, v in done.items()), refresh=False)

        t0 = time.monotonic()
        try:
            report = fn(progress)
        except Exception as err:  # a failed run is reported, the others go on
            report = {"error": f"{type(err).__name__}: {err}"}
        report["wall_s"] = time.monotonic() - t0
        return report

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {name: pool.submit(run, name, fn) for name, _, fn in work}
        results = {name: f.result() for name, f in futures.items()}
    bar.close()
    for name, rep in results.items():
        stages[name] = rep["wall_s"]
    return {"targets": targets, "n_parts": n_parts, "results": results}


def _sequences(args) -> dict[str, int]:
    return {scene: args.sequence_reaches or n for scene, n in SEQUENCES.items()}


def _reach_outputs(runs: dict, reaching: Path, learn_grid: float, sequences: dict[str, int]) -> tuple[dict, dict]:
    """Write the reach and sequence reports and figures; returns (summary, failures)."""
    from body import load_scene
    from brain.reaching import grid_goals
    from experiments import reach_figures
    from experiments.cli import write_json

    summary, failures = {}, {}
    parts = [runs["results"][f"reach{k}"] for k in range(runs["n_parts"])]
    bad = [p["error"] for p in parts if "error" in p]
    if bad:
        failures["reach"] = bad
    else:
        report = _merge_reach(parts)
        report["figures"] = {
            "errors": str(reach_figures.reach_errors(report, reaching / "reach_errors.png")),
            "error_map": str(reach_figures.error_map(report, reaching / "reach_error_map.png", grid_goals(learn_grid))),
            "precision": str(reach_figures.precision_scatter(report, reaching / "reach_precision.png")),
        }
        write_json(reaching / "reach.json", report)
        summary["reach"] = report["summary"]
    for scene, n in sequences.items():
        rep = runs["results"][f"sequence_{scene}"]
        if "error" in rep:
            failures[f"sequence_{scene}"] = rep["error"]
            continue
        png = reach_figures.sequence(rep, list(load_scene(scene).objects), reaching / f"sequence_{scene}.png")
        rep["figures"] = {"sequence": str(png)}
        write_json(reaching / f"sequence_{scene}.json", rep)
        s = dict(rep["summary"])
        s["order"] = [r["nearest"] for r in rep["reaches"]]
        s["asked"] = n
        summary[f"sequence_{scene}"] = s
    runs_ob = {name: runs["results"][name] for name in OBSTACLE_RUNS}
    bad = {name: rep["error"] for name, rep in runs_ob.items() if "error" in rep}
    if bad:
        failures.update(bad)
    else:
        from experiments.obstacle import ObstacleConfig, figure, obstacle_report

        report = obstacle_report(ObstacleConfig(), runs_ob["obstacle_declared"], runs_ob["obstacle_control"])
        report["figures"] = {"paths": str(figure(report, reaching / "obstacle_paths.png"))}
        write_json(reaching / "obstacle.json", report)
        summary["obstacle"] = report["summary"]
    return summary, failures


# ---- checks against the "must show" and the index page ---------------------------------------------------


def _checks(summary: dict) -> dict:
    out = {}
    learn = summary.get("learn")
    if learn:
        out["every learning act in the paper's order"] = learn["acts_in_order"] == learn["n"] > 0
        if "acts_fixated" in learn:  # summaries written before it was measured do not have it
            out["every learning act fixated its hand"] = learn["acts_fixated"] == learn["n"] > 0
    reach = summary.get("reach")
    if reach and reach["mean_error_m"] is not None:
        out[">= 40 test targets, all reached"] = reach["n"] >= 40 and reach["reached"] == reach["n"]
        out["reach max error < 5 cm"] = reach["max_error_m"] < 0.05
        out["reach mean error < 2 cm"] = reach["mean_error_m"] < 0.02
    three = summary.get("sequence_three")
    if three:
        out["three: each object reached 3 times, error < 5 cm"] = (
            three["n"] == 9
            and all(v == 3 for v in three["per_object"].values())
            and three["max_error_m"] is not None
            and three["max_error_m"] < 0.05
        )
    arc = summary.get("sequence_arc")
    if arc:
        out["arc: all nine targets reached, error < 5 cm"] = (
            arc["n"] == 9
            and all(v == 1 for v in arc["per_object"].values())
            and arc["max_error_m"] is not None
            and arc["max_error_m"] < 0.05
        )
    ob = summary.get("obstacle")
    if ob:
        from experiments.obstacle import keeps_clear_and_reaches

        out["obstacle: hand keeps clear and reaches"] = keeps_clear_and_reaches(ob)
    else:
        out["obstacle: hand keeps clear and reaches"] = None  # not run
    return out


def _cm(x) -> str:
    return "-" if x is None else f"{100 * x:.1f} cm"


def _write_index(out: Path, summary: dict | None = None, timing: dict | None = None) -> None:
    from experiments.reach import fixations

    esc = html.escape
    parts = [
        "<!doctype html><meta charset=utf-8><title>lookreach results</title>",
        "<style>body{font-family:sans-serif;max-width:1000px}td,th{padding:2px 8px;text-align:left}"
        "img{max-width:950px}</style><h1>lookreach results</h1>",
    ]
    if summary:
        rows = []
        look = summary.get("looking") or {}
        if look.get("n") and not look.get("stopped"):
            rows.append(
                (
                    "learning to look",
                    f"{look['n']} saccades: median error "
                    f"{look['initial_median_error_deg']:.2f} deg (first {look['window']}) -> "
                    f"{look['final_median_error_deg']:.2f} deg (last {look['window']})"
                    + (" (gain map reused from an earlier run)" if look.get("reused") else ""),
                )
            )
        learn = summary.get("learn")
        if learn:
            rows.append(
                (
                    "look and learn (10 cm grid)",
                    f"{learn['n']} learning acts, {learn['acts_in_order']} with "
                    f"the intentions in the paper's order; {fixations(learn)}; {learn['sim_time_s']:.0f} s of "
                    "robot time",
                )
            )
        reach = summary.get("reach")
        if reach:
            rows.append(
                (
                    "reaching (5 cm test grid)",
                    f"{reach['reached']}/{reach['n']} reached; error mean "
                    f"{_cm(reach['mean_error_m'])}, max {_cm(reach['max_error_m'])}; {reach['within_5cm']} "
                    f"within 5 cm, {reach['within_2cm']} within 2 cm",
                )
            )
        for scene in SEQUENCES:
            s = summary.get(f"sequence_{scene}")
            if s:
                rows.append(
                    (
                        f"sequence {scene}",
                        f"{s['n']} reaches, order {' '.join(s['order'])}; per object "
                        f"{s['per_object']}; error mean {_cm(s['mean_error_m'])}, max {_cm(s['max_error_m'])}",
                    )
                )
        ob = summary.get("obstacle")
        if ob:
            rows.append(
                (
                    "obstacle run",
                    f"min clearance {_cm(ob['min_clearance_m'])} with the post declared, "
                    f"{_cm(ob['control_min_clearance_m'])} without (control; < 0: through the post); "
                    f"{'reached' if ob['reached'] else 'NOT reached'}, error {_cm(ob['error_m'])}, "
                    f"{ob['time_s']:.1f} s",
                )
            )
        for name, err in summary.get("failures", {}).items():
            rows.append((f"FAILED: {name}", str(err)))
        if timing:
            stages = ", ".join(f"{k} {v:.0f} s" for k, v in timing["stages_s"].items())
            rows.append(
                (
                    "wall time",
                    f"{timing['wall_s']:.0f} s ({stages}); {timing['cpus']} cores, load average "
                    f"{timing['load_average_start'][0]:.1f} at the start; rig: {timing['rig']}",
                )
            )
        parts.append(
            "<h2>Summary</h2><table>"
            + "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in rows)
            + "</table>"
        )
        checks = summary.get("checks", {})
        if checks:
            parts.append(
                "<h2>Checks (issue 6, must show)</h2><table>"
                + "".join(
                    f"<tr><th>{esc(k)}</th><td>{'met' if v else ('not run' if v is None else 'NOT met')}</td></tr>"
                    for k, v in checks.items()
                )
                + "</table>"
            )
    figures, files = [], []
    for path in sorted(out.rglob("*")):
        if path.is_file() and path.suffix in (".png", ".json", ".npz") and not path.name.startswith("."):
            rel = path.relative_to(out).as_posix()
            files.append(f'<li><a href="{esc(rel)}">{esc(rel)}</a></li>')
            if path.suffix == ".png":
                figures.append(f'<h3>{esc(rel)}</h3><a href="{esc(rel)}"><img src="{esc(rel)}"></a>')
    parts.append("<h2>Figures</h2>" + "\n".join(figures))
    parts.append("<h2>Files</h2><ul>" + "\n".join(files) + "</ul>\n")
    (out / "index.html").write_text("\n".join(parts))


def _git_commit() -> str | None:
    try:
        root = Path(__file__).resolve().parent.parent
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5
        )
        return rev.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def _run(args: argparse.Namespace) -> int:
    from brain.reaching import GRID_SPACING_RANGE
    from experiments.reach import stall_text
    from lookreach.cli import CliError, output_folder

    if not 0.01 <= args.test_grid <= 0.2:
        raise CliError(f"--test-grid: expected a spacing in [0.01, 0.2] m, got {args.test_grid}")
    low, high = GRID_SPACING_RANGE
    if not low <= args.learn_grid <= high:
        raise CliError(f"--learn-grid: expected a spacing in [{low:g}, {high:g}] m, got {args.learn_grid}")
    if args.jobs is None:
        args.jobs = default_jobs()
    output_folder(args.out, "--out")
    t_start, load_start = time.monotonic(), os.getloadavg()
    started, commit = datetime.datetime.now(datetime.UTC), _git_commit()
    stages: dict[str, float] = {}
    t = time.monotonic()
    _fields(args.out, args.seed)
    stages["fields"] = time.monotonic() - t
    if args.fields_only:
        _write_index(args.out)
        return 0
    inproc = ["--in-process"] if args.in_process else []
    summary: dict = {"failures": {}}
    looking, reaching = args.out / "looking", args.out / "reaching"
    reaching.mkdir(parents=True, exist_ok=True)
    gains = looking / "gains.npz"

    # learning to look, unless a gain map is there
    reused = not args.relearn_look and _usable_gains(gains)
    status = 0
    t = time.monotonic()
    if reused:
        print(f"learn-look: reusing the gain map {gains} (--relearn-look runs it again)")
    else:
        status = _command(
            [
                "learn-look",
                "--saccades",
                str(args.saccades),
                "--seed",
                str(args.seed),
                "--report",
                str(looking / "report.json"),
                "--out",
                str(looking),
                *inproc,
            ]
        )
    stages["learn_look"] = time.monotonic() - t
    look = (_read(looking / "report.json") or {}).get("summary") or {}
    if status:
        stopped = look.get("stopped")
        summary["failures"]["learn-look"] = f"exit status {status}" + (f": stopped: {stopped}" if stopped else "")
    summary["looking"] = {**look, "reused": reused}

    # look and learn over the 10 cm grid
    maps = reaching / "maps.npz"
    if not summary["failures"]:
        t = time.monotonic()
        status = _command(
            [
                "learn",
                "--grid",
                str(args.learn_grid),
                "--gains",
                str(gains),
                "--seed",
                str(args.seed),
                "--out",
                str(maps),
                "--report",
                str(reaching / "learn.json"),
                *inproc,
            ]
        )
        stages["learn"] = time.monotonic() - t
        learn = _read(reaching / "learn.json")
        if status or learn is None:
            stalled = (learn or {}).get("summary", {}).get("stalled")
            summary["failures"]["learn"] = f"exit status {status}" + (f": {stall_text(stalled)}" if stalled else "")
        else:
            summary["learn"] = learn["summary"]

    # reaching on the test grid and the two sequences
    if not summary["failures"]:
        runs = _after_learning(args, maps, stages)
        got, failures = _reach_outputs(runs, reaching, args.learn_grid, _sequences(args))
        summary.update(got)
        summary["failures"].update(failures)
    summary["checks"] = _checks(summary)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")

    timing = {
        "wall_s": time.monotonic() - t_start,
        "date": started.isoformat(timespec="seconds"),
        "stages_s": stages,
        "complete": not summary["failures"],
        "gains_reused": reused,
        "rig": "in-process" if args.in_process else "bus (BusRig: brain and body processes, lockstep)",
        "jobs": 1 if args.in_process else args.jobs,
        "learn_grid": args.learn_grid,
        "test_targets": len(offset_grid(args.test_grid)),
        "cpus": os.cpu_count(),
        "load_average_start": list(load_start),
        "load_average_end": list(os.getloadavg()),
        "commit": commit,
    }
    (args.out / "demo_timing.json").write_text(json.dumps(timing, indent=1) + "\n")
    _write_index(args.out, summary, timing)
    print(
        f"demo: {timing['wall_s']:.0f} s wall ({', '.join(f'{k} {v:.0f} s' for k, v in stages.items())}); "
        f"checks {summary['checks']}; failures {summary['failures'] or 'none'}; index {args.out / 'index.html'}"
    )
    return 1 if summary["failures"] else 0
