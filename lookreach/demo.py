"""``lookreach demo``: the main job of ``make demo``.

1. The three regimes every module of the brain is made of (detection, selection, working memory), as space-time plots
   of 1-D fields: ``OUT/field_regimes.png`` and the measured peak counts in ``OUT/field_regimes.json``.
2. Learning to look: saccade gain adaptation from naive gains, brain and body as two processes over the bus in
   lockstep (``lookreach learn-look``): ``OUT/looking/``.
3. ``OUT/index.html`` links the reports and figures.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from brain.dnf import Architecture, Field, GaussInput, Kernel, Simulator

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


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main demonstration and write its figures and reports")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    p.add_argument("--seed", type=int, default=1, help="noise seed (default: 1)")
    p.add_argument("--saccades", type=int, default=300, help="saccades of the learn-look run (default: 300)")
    p.add_argument("--fields-only", action="store_true", help="only the field-regime figure (seconds, no robot)")
    p.set_defaults(func=_run)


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


def _run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, len(REGIMES), figsize=(4.2 * len(REGIMES), 3.6), sharey=True,
                             layout="constrained")
    summary = {}
    for ax, name in zip(axes, REGIMES, strict=True):
        rows, counts = simulate_regime(name, args.seed)
        summary[name] = counts
        t_on = REGIMES[name][2]
        im = ax.imshow(rows, aspect="auto", origin="lower", cmap="RdBu_r", vmin=-8, vmax=8,
                       extent=(0, N, 0, rows.shape[0] * 0.01))
        ax.axhline(t_on, color="k", lw=0.8, ls="--")
        ax.set_title(f"{name}: {counts['peaks_with_input']} peak(s) on, {counts['peaks_after_removal']} off")
        ax.set_xlabel("field position [cells]")
    axes[0].set_ylabel("time [s] (input removed at dashed line)")
    fig.colorbar(im, ax=axes, label="activation u")
    png = args.out / "field_regimes.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    (args.out / "field_regimes.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {png} and {args.out / 'field_regimes.json'}: {summary}")
    if args.fields_only:
        return 0
    from lookreach.cli import main as lookreach

    looking = args.out / "looking"
    status = lookreach(["learn-look", "--saccades", str(args.saccades), "--seed", str(args.seed),
                        "--report", str(looking / "report.json"), "--out", str(looking)])
    _write_index(args.out)
    return status


def _write_index(out: Path) -> None:
    rows = []
    for path in sorted(out.rglob("*")):
        if path.suffix in (".png", ".json", ".npz") and path.name != "index.html":
            rel = path.relative_to(out)
            img = f'<br><img src="{rel}" style="max-width:900px">' if path.suffix == ".png" else ""
            rows.append(f'<li><a href="{rel}">{rel}</a>{img}</li>')
    html = ("<!doctype html><meta charset=utf-8><title>lookreach results</title>"
            "<h1>lookreach results</h1><ul>" + "\n".join(rows) + "</ul>\n")
    (out / "index.html").write_text(html)
