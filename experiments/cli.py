"""Experiment commands: ``lookreach learn-look``, ``lookreach learn`` (the gaze -> hand map), ``lookreach reach``,
``lookreach sequence``, ``lookreach obstacle``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from experiments import LEARN_LOOK_SACCADES, MAX_REACHES, MAX_SACCADES
from lookreach import jsondoc
from lookreach.argtypes import count, finite_float, path_arg, positive_float, seed


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learn-look", help="saccade gain adaptation from naive gains (report, figures, gain map)")
    p.add_argument(
        "--saccades",
        type=count(MAX_SACCADES, "saccades"),
        default=LEARN_LOOK_SACCADES,
        help="number of saccades (default: %(default)s)",
    )
    p.add_argument("--scene", help="scene whose objects stay on the table as distractors (name or JSON file)")
    p.add_argument(
        "--colour", default="red", type=str.lower, help="colour of the target object (a named colour, default red)"
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of object placement and neural noise")
    p.add_argument("--report", type=path_arg, required=True, help="JSON report to write")
    p.add_argument("--out", type=path_arg, required=True, help="folder for figures and the learned gain map")
    p.add_argument(
        "--in-process",
        action="store_true",
        help="run brain and body in this process instead of two processes over the bus",
    )
    p.set_defaults(func=_learn_look)

    p = sub.add_parser("learn", help="look-and-learn the gaze -> hand map over a grid of hand goals (Figs. 5, 7)")
    p.add_argument("--grid", type=positive_float, default=0.10, help="spacing of the hand goals [m] (default 0.10)")
    p.add_argument("--out", type=path_arg, required=True, help="maps file to write (gain map and gaze -> hand map)")
    p.add_argument("--report", type=path_arg, required=True, help="JSON report to write (figures go beside it)")
    p.add_argument("--gains", type=path_arg, help="a learned gain map (maps file); without it learn-look runs first")
    p.add_argument(
        "--saccades",
        type=count(MAX_SACCADES, "saccades"),
        default=LEARN_LOOK_SACCADES,
        help="learn-look saccades when no --gains (default: %(default)s)",
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the neural noise and the learn-look placement")
    p.add_argument("--in-process", action="store_true", help="brain and body in this process (no bus)")
    p.set_defaults(func=_learn)

    p = sub.add_parser("reach", help="reach for objects placed at given targets with learned maps (Figs. 6, 8)")
    p.add_argument("--maps", type=path_arg, required=True, help="maps file written by 'lookreach learn'")
    p.add_argument("--targets", type=path_arg, required=True, help='JSON file: [{"x": .., "y": ..}, ...] [m]')
    p.add_argument("--report", type=path_arg, required=True, help="JSON report to write (a figure goes beside it)")
    p.add_argument(
        "--colour", default="red", type=str.lower, help="colour of the objects (a named colour, default red)"
    )
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--in-process", action="store_true", help="brain and body in this process (no bus)")
    p.set_defaults(func=_reach)

    p = sub.add_parser("sequence", help="autonomous looking and reaching among the objects of a scene (Fig. 9)")
    p.add_argument("--scene", required=True, help="scene with the objects (three, arc, or a JSON file)")
    p.add_argument("--maps", type=path_arg, required=True, help="maps file written by 'lookreach learn'")
    p.add_argument("--reaches", type=count(MAX_REACHES, "reaches"), default=9, help="number of reaches (default 9)")
    p.add_argument("--report", type=path_arg, required=True, help="JSON report to write")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--in-process", action="store_true", help="brain and body in this process (no bus)")
    p.add_argument(
        "--stands",
        choices=("auto", "as-given"),
        default="auto",
        help="auto (default): objects lying on the table get a grey stand that brings their centre to the height "
        "the maps relate gaze to the hand at, as 'reach' places its targets; as-given: the scene's heights",
    )
    p.set_defaults(func=_sequence)

    p = sub.add_parser(
        "obstacle",
        help="reach past a declared obstacle on the straight path, and a control run "
        "without it (report, top-view figure)",
    )
    p.add_argument("--maps", type=path_arg, required=True, help="maps file written by 'lookreach learn'")
    p.add_argument("--report", type=path_arg, required=True, help="JSON report to write (a figure goes beside it)")
    p.add_argument(
        "--target",
        type=finite_float,
        nargs=2,
        metavar=("X", "Y"),
        help="target object position [m] (default: experiments.obstacle.ObstacleConfig's, 0.60 0.15)",
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of both runs' brains")
    p.add_argument("--in-process", action="store_true", help="brain and body in this process (no bus)")
    p.set_defaults(func=_obstacle)


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    return x


def write_json(path: Path, doc: dict) -> None:
    """Write ``doc`` atomically: to a temporary file beside ``path``, renamed over it (removed if that fails)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(json.dumps(_json_safe(doc), indent=1) + "\n")
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def check_reach_maps(path: Path) -> None:
    """A maps file to reach with, checked before any robot starts: readable, and holding a learned gaze -> hand map
    (learn-look's gain map alone, or a map with no weight learned, reaches nothing); CliError if not."""
    from brain.maps import MapsError, load_maps
    from lookreach.cli import CliError

    try:
        maps, _ = load_maps(path)
    except MapsError as err:
        raise CliError(str(err)) from None
    if "reach_map" not in maps or not maps["reach_map"].any():
        raise CliError(
            f"{path}: holds no learned gaze -> hand map (a gain map from learn-look?); make one with 'lookreach learn'"
        )


def make_rig(in_process: bool, seed: int, scene=None):
    """A rig with a fresh brain whose body's table holds the objects of ``scene`` (a loaded body.Scene, or None)."""
    from experiments.rig import InProcessRig

    if in_process:
        from brain.controller import Brain, BrainConfig

        return InProcessRig(Brain(BrainConfig(seed=seed)), scene=scene)
    rig = _bus_rig(seed=seed)
    for obj in scene.objects if scene is not None else ():
        rig.add(obj)
    return rig


def _learn_look(args: argparse.Namespace) -> int:
    import numpy as np
    from tqdm import tqdm

    from body import load_scene
    from body.scene import NAMED_COLOURS, SceneError, scene_path
    from experiments import figures
    from experiments.colours import check_distinct, check_visible
    from experiments.learn_look import LearnLookConfig, free_position, run_learn_look
    from experiments.replay import saccade_snapshots
    from lookreach.cli import CliError, distinct_paths, output_file, output_folder

    if args.colour not in NAMED_COLOURS:
        raise CliError(f"--colour: unknown colour {args.colour!r} (known: {', '.join(NAMED_COLOURS)})")
    cfg = LearnLookConfig(saccades=args.saccades, seed=args.seed, colour=args.colour)
    try:
        scene = load_scene(args.scene) if args.scene else None
    except SceneError as err:
        raise CliError(f"--scene: {err}") from None
    try:
        check_visible(args.colour, NAMED_COLOURS[args.colour])
        check_distinct(NAMED_COLOURS[args.colour], scene.objects if scene is not None else [])
    except ValueError as err:
        raise CliError(f"--colour: {err}") from None
    distractors = scene.objects if scene is not None else ()
    try:  # the ball can be placed clear of the scene's objects (draws of a generator of its own: the run's are kept)
        free_position(np.random.default_rng(args.seed), cfg, distractors)
    except ValueError as err:
        raise CliError(f"--scene: {err}") from None
    gains = args.out / "gains.npz"
    pngs = {tag: args.out / f"{tag}.png" for tag in ("saccade_errors", "gain_map", "saccade_profile")}
    distinct_paths(
        {"--report": args.report, "the gain map (--out)": gains, **{f"--out's {t}.png": p for t, p in pngs.items()}},
        {"--out": args.out},
        {"--scene": scene_path(args.scene) if args.scene else None},
    )
    gains = gains.resolve()
    output_file(args.report, "--report")
    output_folder(args.out, "--out")
    rig = make_rig(args.in_process, args.seed, scene)
    with rig, tqdm(total=cfg.saccades, desc="saccades", unit="saccade") as bar:
        report = run_learn_look(rig, cfg, progress=lambda n: bar.update(n - bar.n), distractors=distractors)
        stopped = report["summary"]["stopped"]
        if stopped is None:
            rig.save_maps(gains)
    if stopped is not None:
        # A gain map adapted over fewer saccades than asked is not written: the demo and `learn --gains` would take
        # it for a finished one.
        return _stopped("learn-look", args.report, report, f"stopped: {stopped}; gain map not written")
    from brain.maps import load_maps

    maps, meta = load_maps(gains)
    report["gain_map"] = str(gains)
    snapshots, profile = saccade_snapshots(gains, cfg.colour, seed=args.seed)
    report["figures"] = {
        "errors": str(figures.saccade_errors(report, pngs["saccade_errors"])),
        "gain_map": str(figures.gain_map(maps["gain_map"], tuple(meta["looking"]["naive_gains"]), pngs["gain_map"])),
        "saccade": str(figures.saccade_profile(profile, snapshots, pngs["saccade_profile"])),
    }
    write_json(args.report, report)
    s = report["summary"]
    print(
        f"{s['n']} saccades: median post-saccadic error {s['initial_median_error_deg']:.2f} deg (first "
        f"{s['window']}) -> {s['final_median_error_deg']:.2f} deg (last {s['window']}); predicted vs reached gaze "
        f"{s['median_prediction_error_deg']:.2f} deg; report {args.report}, gain map {gains}"
    )
    return 0


def _stopped(command: str, path: Path, report: dict, text: str) -> int:
    """A run that ended short of what was asked: its report written all the same, the reason on stderr, status 1."""
    write_json(path, report)
    print(f"lookreach {command}: {text}; report {path}", file=sys.stderr)
    return 1


def _brain_rig(
    in_process: bool,
    seed: int,
    grid: float | None = None,
    maps: Path | None = None,
    ns: str = "caren",
    gains_only: bool = False,
):
    """A rig whose brain has the learning goals of ``grid`` and, if given, the maps of ``maps`` loaded (only its gain
    map with ``gains_only``; over the bus under namespace ``ns``)."""
    from brain.maps import MapsError, load_maps
    from experiments.rig import InProcessRig
    from lookreach.cli import CliError

    if maps is not None and not maps.is_file():
        raise CliError(f"{maps}: no such maps file")
    if in_process:
        from brain.controller import Brain, BrainConfig

        brain = Brain(BrainConfig(seed=seed, learn_grid=grid or 0.10))
        if maps is not None:
            try:
                brain.load_maps(maps, reach=not gains_only)
            except MapsError as err:
                raise CliError(str(err)) from None
        return InProcessRig(brain)
    options: dict = {"grid": grid or 0.10}
    if maps is not None:
        try:  # the file's format here, before two processes start (the brain process checks its shapes)
            load_maps(maps)
        except MapsError as err:
            raise CliError(str(err)) from None
        options["gains" if gains_only else "maps"] = str(maps.resolve())
    return _bus_rig(ns=ns, seed=seed, brain_options=options)


def _bus_rig(**kwargs):
    """A BusRig; a rig that cannot start (a process ended: its own message is above) is a CLI error, not a trace."""
    from experiments.rig import BusRig, ProcessExited, RigError
    from lookreach.cli import CliError

    try:
        return BusRig(**kwargs)
    except ProcessExited as err:
        raise CliError(f"{err} (its message is above)") from None
    except RigError as err:
        raise CliError(str(err)) from None


def _learn(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from brain.maps import load_maps
    from brain.reaching import GRID_SPACING_RANGE, grid_goals
    from experiments import reach_figures
    from experiments.learn_look import OBJECT as LEARN_LOOK_OBJECT
    from experiments.learn_look import LearnLookConfig, run_learn_look
    from experiments.reach import LearnConfig, fixations, run_learn, stall_text
    from lookreach.cli import CliError, distinct_paths, output_file

    low, high = GRID_SPACING_RANGE
    if not low <= args.grid <= high:
        raise CliError(f"--grid: expected a spacing in [{low:g}, {high:g}] m, got {args.grid:g}")
    n_goals = len(grid_goals(args.grid))
    figures = {tag: beside(args.report, tag) for tag in ("intentions", "map")}
    written = {"--report": args.report, **{f"--report's {tag} figure": p for tag, p in figures.items()}}
    distinct_paths({"--out": args.out, **written})
    # --out may be the --gains file (relearning in place): it is read when the rig starts, replaced atomically at
    # the end.
    distinct_paths(written, inputs={"--gains": args.gains})
    output_file(args.out, "--out")
    output_file(args.report, "--report")
    rig = _brain_rig(args.in_process, args.seed, args.grid, args.gains, gains_only=True)
    with rig:
        look = None
        if args.gains is None:
            with tqdm(total=args.saccades, desc="learn-look", unit="saccade") as bar:
                look = run_learn_look(
                    rig,
                    LearnLookConfig(saccades=args.saccades, seed=args.seed),
                    progress=lambda n: bar.update(n - bar.n),
                )
            if look["summary"]["stopped"] is not None:
                report = {"experiment": "learn", "grid": args.grid, "learn_look_summary": look["summary"]}
                text = f"learn-look stopped: {look['summary']['stopped']}; no learning, maps not written"
                return _stopped("learn", args.report, report, text)
            # Learning starts as it does with --gains: the table clear and the robot in its initial posture (where
            # learn-look's last object left the head, the camera need not see the hand at the first goal).
            rig.remove(LEARN_LOOK_OBJECT)
            rig.reset()
        with tqdm(total=n_goals, desc="learning acts", unit="act") as bar:
            report = run_learn(rig, LearnConfig(), progress=lambda n: bar.update(n - bar.n))
        stalled = report["summary"]["stalled"]
        # A stalled run leaves --out (maybe an earlier run's maps) alone; learn-look's gain map, if it ran, is kept
        # beside it for a run with --gains (unless that name is the report's).
        kept = args.out.with_name(args.out.stem + ".gains.npz")
        if stalled is None:
            rig.save_maps(args.out.resolve())
        if stalled is None or look is None or kept.resolve() == args.report.resolve():
            kept = None
        else:
            rig.save_maps(kept.resolve())
    report["grid"] = args.grid
    if look is not None:
        report["learn_look_summary"] = look["summary"]
    if stalled is not None:
        report["gain_map_kept"] = None if kept is None else str(kept)
        write_json(args.report, report)
        also = "" if kept is None else f"; learn-look's gain map in {kept} (reuse it with --gains)"
        print(f"lookreach learn: {stall_text(stalled)}; maps not written{also}; report {args.report}", file=sys.stderr)
        return 1
    report["maps"] = str(args.out)
    maps, _ = load_maps(args.out)
    report["figures"] = {
        "intentions": str(reach_figures.intentions(report, figures["intentions"])),
        "map": str(reach_figures.map_tiles(maps["reach_map"], figures["map"])),
    }
    write_json(args.report, report)
    s = report["summary"]
    print(
        f"{s['n']} learning acts ({s['acts_in_order']} in the paper's order, {fixations(s)}) in "
        f"{s['sim_time_s']:.1f} s of robot time; maps {args.out}, report {args.report}"
    )
    return 0


def beside(report: Path, tag: str) -> Path:
    """The figure ``tag`` written beside a report: ``r.json`` -> ``r_<tag>.png``."""
    base = report.with_suffix("")
    return base.with_name(f"{base.name}_{tag}.png")


def _load_targets(path: Path) -> list[tuple[float, float]]:
    """``[{"x": .., "y": ..}, ...]`` [m] (or ``{"targets": [...]}``); anything else is a CliError naming the entry."""
    from lookreach.cli import CliError

    try:
        doc = jsondoc.parse(jsondoc.read_text(path))
    except UnicodeDecodeError as err:
        raise CliError(f"--targets: {path} is not UTF-8 text: {err}") from None
    except (OSError, ValueError) as err:
        raise CliError(f"--targets: {err}") from None
    items = doc.get("targets") if isinstance(doc, dict) else doc
    if not isinstance(items, list):
        raise CliError('--targets: expected a JSON list of {"x": .., "y": ..} [m]') from None
    if not items:
        raise CliError("--targets: no targets")
    targets = []
    for i, t in enumerate(items):
        if not isinstance(t, dict) or not {"x", "y"} <= set(t):
            raise CliError(f'--targets: target {i}: expected {{"x": .., "y": ..}} [m], got {json.dumps(t)[:80]}')
        unknown = sorted(set(t) - {"x", "y"})
        if unknown:
            raise CliError(f"--targets: target {i}: unknown key {unknown[0]!r} (a target has only x and y [m])")
        xy = (t["x"], t["y"])
        if not all(jsondoc.is_finite_number(v) for v in xy):
            raise CliError(f"--targets: target {i}: x and y must be finite numbers [m], got {json.dumps(t)[:80]}")
        targets.append((float(xy[0]), float(xy[1])))
    return targets


def _reach(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from body.scene import NAMED_COLOURS
    from brain.reaching.goals import WORKSPACE
    from experiments import reach_figures
    from experiments.colours import check_visible
    from experiments.reach import ReachConfig, run_reach
    from lookreach.cli import CliError, distinct_paths, output_file

    if args.colour not in NAMED_COLOURS:
        raise CliError(f"--colour: unknown colour {args.colour!r} (known: {', '.join(NAMED_COLOURS)})")
    try:
        check_visible(args.colour, NAMED_COLOURS[args.colour])
    except ValueError as err:
        raise CliError(f"--colour: {err}") from None
    targets = _load_targets(args.targets)
    (x0, x1), (y0, y1) = WORKSPACE
    outside = [(x, y) for x, y in targets if not (x0 <= x <= x1 and y0 <= y <= y1)]
    if outside:  # on the table, so they run; but the maps were learned over the workspace alone
        shown = ", ".join(f"({x:g}, {y:g})" for x, y in outside[:5]) + (" ..." if len(outside) > 5 else "")
        print(
            f"lookreach reach: warning: {len(outside)} target(s) outside the workspace the maps were learned over "
            f"(x {x0:g}..{x1:g}, y {y0:g}..{y1:g} m): {shown}; expect them missed",
            file=sys.stderr,
        )
    try:
        cfg = ReachConfig(targets=tuple(targets), colour=args.colour)
    except ValueError as err:
        raise CliError(f"--targets: {err}") from None
    errors_png = beside(args.report, "errors")
    distinct_paths(
        {"--report": args.report, "--report's errors figure": errors_png},
        inputs={"--maps": args.maps, "--targets": args.targets},
    )
    check_reach_maps(args.maps)
    output_file(args.report, "--report")
    rig = _brain_rig(args.in_process, args.seed, maps=args.maps)
    with rig, tqdm(total=len(targets), desc="reaches", unit="target") as bar:
        report = run_reach(rig, cfg, progress=lambda n: bar.update(n - bar.n))
    report["maps"] = str(args.maps)
    report["figures"] = {"errors": str(reach_figures.reach_errors(report, errors_png))}
    write_json(args.report, report)
    s = report["summary"]
    mean = "-" if s["mean_error_m"] is None else f"{100 * s['mean_error_m']:.1f} cm"
    peak = "-" if s["max_error_m"] is None else f"{100 * s['max_error_m']:.1f} cm"
    print(f"{s['reached']}/{s['n']} targets reached; error mean {mean}, max {peak}; report {args.report}")
    return 0


def _sequence(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from body import load_scene
    from body.scene import Scene, scene_path
    from experiments.colours import check_sequence_colours
    from experiments.reach import SequenceConfig, on_stands, parallax_warnings, run_sequence
    from lookreach.cli import CliError, distinct_paths, output_file

    try:
        objects = list(load_scene(args.scene).objects)
        check_sequence_colours(objects)
        raised: list[str] = []
        if args.stands == "auto":
            objects, raised = on_stands(objects)
            if raised:
                Scene.of(objects)  # a raised object must not reach into another (the file's were checked)
    except ValueError as err:  # a SceneError, or a scene whose colours a sequence cannot tell apart
        raise CliError(f"--scene: {err}") from None
    distinct_paths({"--report": args.report}, inputs={"--maps": args.maps, "--scene": scene_path(args.scene)})
    for text in raised:
        print(f"lookreach sequence: {text} (--stands as-given keeps it on the table)", file=sys.stderr)
    warnings = parallax_warnings(objects)
    for text in warnings:
        print(f"lookreach sequence: warning: {text}", file=sys.stderr)
    check_reach_maps(args.maps)
    output_file(args.report, "--report")
    rig = _brain_rig(args.in_process, args.seed, maps=args.maps)
    cfg = SequenceConfig(reaches=args.reaches)
    with rig, tqdm(total=cfg.reaches, desc="reaches", unit="reach") as bar:
        report = run_sequence(rig, objects, cfg, progress=lambda n: bar.update(n - bar.n))
    report["scene"] = args.scene
    report["stands"] = {"mode": args.stands, "raised": raised}
    report["warnings"] = warnings
    write_json(args.report, report)
    s = report["summary"]
    mean = "-" if s["mean_error_m"] is None else f"{100 * s['mean_error_m']:.1f} cm"
    print(
        f"{s['n']} reaches, per object {s['per_object']}; distance to the nearest object mean {mean}; "
        f"report {args.report}"
    )
    if s["n"] >= len(objects) and s["never_nearest"]:
        print(f"lookreach sequence: warning: never reached: {', '.join(s['never_nearest'])}", file=sys.stderr)
    if s["stopped"] is not None:
        print(f"lookreach sequence: stopped: {s['stopped']}", file=sys.stderr)
        return 1
    return 0


def obstacle_runs(cfg, rig_for, progress=None, parallel: bool = True) -> dict:
    """The obstacle run and its control, each on its own fresh rig of the same seed (``rig_for(name)`` makes it: both
    start from the same brain state, noise generator included), side by side when ``parallel``; returns the report."""
    from concurrent.futures import ThreadPoolExecutor

    from experiments.obstacle import obstacle_report, run_path

    def one(declare: bool) -> dict:
        with rig_for("declared" if declare else "control") as rig:
            return run_path(rig, cfg, declare, None if progress is None else (lambda n: progress(declare, n)))

    if parallel:
        with ThreadPoolExecutor(max_workers=2) as pool:
            runs = [pool.submit(one, d) for d in (True, False)]
            declared, control = (f.result() for f in runs)
    else:
        declared, control = one(True), one(False)
    return obstacle_report(cfg, declared, control)


def _obstacle(args: argparse.Namespace) -> int:
    import os
    import threading

    from tqdm import tqdm

    from experiments.obstacle import ObstacleConfig, figure, scene_objects
    from lookreach.cli import CliError, distinct_paths, output_file

    try:
        cfg = ObstacleConfig() if args.target is None else ObstacleConfig(target=tuple(args.target))
        scene_objects(cfg)  # both objects on the table, and room for the hand around the post
    except ValueError as err:
        raise CliError(f"--target: {err}") from None
    paths_png = beside(args.report, "paths")
    distinct_paths({"--report": args.report, "--report's paths figure": paths_png}, inputs={"--maps": args.maps})
    check_reach_maps(args.maps)
    output_file(args.report, "--report")
    ns = f"caren/obstacle{os.getpid()}"
    lock = threading.Lock()
    done = {True: 0, False: 0}
    with tqdm(total=2 * cfg.max_steps, desc="obstacle + control runs", unit="step") as bar:

        def progress(declare: bool, n: int) -> None:
            with lock:
                done[declare] = n
                bar.update(sum(done.values()) - bar.n)

        report = obstacle_runs(
            cfg,
            lambda name: _brain_rig(args.in_process, args.seed, maps=args.maps, ns=f"{ns}/{name}"),
            progress,
            parallel=not args.in_process,
        )
    report["maps"] = str(args.maps)
    report["seed"] = args.seed
    report["rig"] = "in-process" if args.in_process else "bus"
    args.report.parent.mkdir(parents=True, exist_ok=True)
    report["figures"] = {"paths": str(figure(report, paths_png))}
    write_json(args.report, report)
    s = report["summary"]
    print(
        f"obstacle run: min clearance {100 * s['min_clearance_m']:.1f} cm (without declaring it "
        f"{100 * s['control_min_clearance_m']:.1f} cm), {'reached' if s['reached'] else 'NOT reached'} with error "
        f"{100 * s['error_m']:.1f} cm in {s['time_s']:.1f} s; hand keeps clear and reaches: "
        f"{s['keeps_clear_and_reaches']}; report {args.report}"
    )
    return 0
