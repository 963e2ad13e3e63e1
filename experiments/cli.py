"""Experiment commands: ``lookreach learn-look`` (more follow with reaching)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learn-look", help="saccade gain adaptation from naive gains (report, figures, gain map)")
    p.add_argument("--saccades", type=_positive_int, default=150, help="number of saccades (default: 150)")
    p.add_argument("--scene", help="scene whose objects stay on the table as distractors (name or JSON file)")
    p.add_argument("--colour", default="red", help="colour of the target object (a named colour, default red)")
    p.add_argument("--seed", type=int, default=0, help="seed of object placement and neural noise")
    p.add_argument("--report", type=Path, required=True, help="JSON report to write")
    p.add_argument("--out", type=Path, required=True, help="folder for figures and the learned gain map")
    p.add_argument("--in-process", action="store_true",
                   help="run brain and body in this process instead of two processes over the bus")
    p.set_defaults(func=_learn_look)


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if n <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {n}")
    return n


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    return x


def write_json(path: Path, doc: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(_json_safe(doc), indent=1) + "\n")
    tmp.replace(path)


def make_rig(in_process: bool, seed: int, scene_name: str | None):
    from body import load_scene
    from experiments.rig import BusRig, InProcessRig

    if in_process:
        from brain.controller import Brain, BrainConfig

        return InProcessRig(Brain(BrainConfig(seed=seed)), scene=load_scene(scene_name) if scene_name else None)
    rig = BusRig(seed=seed)
    if scene_name:
        for obj in load_scene(scene_name).objects:
            rig.add(obj)
    return rig


def _learn_look(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from body.scene import NAMED_COLOURS, SceneError
    from experiments import figures
    from experiments.learn_look import LearnLookConfig, run_learn_look
    from experiments.replay import saccade_snapshots
    from lookreach.cli import CliError

    if args.colour not in NAMED_COLOURS:
        raise CliError(f"--colour: unknown colour {args.colour!r} (known: {', '.join(NAMED_COLOURS)})")
    cfg = LearnLookConfig(saccades=args.saccades, seed=args.seed, colour=args.colour)
    args.out.mkdir(parents=True, exist_ok=True)
    gains = (args.out / "gains.npz").resolve()
    try:
        rig = make_rig(args.in_process, args.seed, args.scene)
    except (SceneError, FileNotFoundError) as err:
        raise CliError(f"--scene: {err}") from None
    with rig, tqdm(total=cfg.saccades, desc="saccades", unit="saccade") as bar:
        report = run_learn_look(rig, cfg, progress=lambda n: bar.update(n - bar.n))
        rig.save_maps(gains)
    from brain.maps import load_maps

    maps, meta = load_maps(gains)
    report["gain_map"] = str(gains)
    snapshots, profile = saccade_snapshots(gains, cfg.colour, seed=args.seed)
    report["figures"] = {
        "errors": str(figures.saccade_errors(report, args.out / "saccade_errors.png")),
        "gain_map": str(figures.gain_map(maps["gain_map"], tuple(meta["looking"]["naive_gains"]),
                                         args.out / "gain_map.png")),
        "saccade": str(figures.saccade_profile(profile, snapshots, args.out / "saccade_profile.png")),
    }
    write_json(args.report, report)
    s = report["summary"]
    print(f"{s['n']} saccades: median post-saccadic error {s['initial_median_error_deg']:.2f} deg (first "
          f"{s['window']}) -> {s['final_median_error_deg']:.2f} deg (last {s['window']}); predicted vs reached gaze "
          f"{s['median_prediction_error_deg']:.2f} deg; report {args.report}, gain map {gains}")
    return 0
