"""Figures of the reaching experiments: intention time course (Fig. 7), map tiles (Fig. 5), errors (Figs. 6, 8)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CURVES = (("org.learn", "look and learn", "tab:green"), ("org.move_hand", "move hand", "tab:blue"),
          ("org.move_head", "look at hand", "tab:red"), ("org.learn_window", "learning window", "tab:orange"))


def intentions(report: dict, path: Path, acts: int = 3) -> Path:
    """The sigmoided intention nodes over the first ``acts`` learning acts (the paper's Fig. 7)."""
    trace = report["trace"]
    end = report["acts"][min(acts, len(report["acts"])) - 1]["time"] + 0.3 if report["acts"] else trace[-1]["t"]
    rows = [r for r in trace if r["t"] <= end]
    t = np.array([r["t"] for r in rows])
    fig, ax = plt.subplots(figsize=(8, 3.2), layout="constrained")
    for key, label, colour in CURVES:
        ax.plot(t, [r[key] for r in rows], color=colour, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("f(u)")
    ax.legend(fontsize=8, ncol=4, loc="upper center")
    ax.set_title(f"intention nodes during {acts} learning acts", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def map_tiles(W: np.ndarray, path: Path, every: int = 4) -> Path:
    """W(pan, tilt, x, y): hand-space tiles placed at gaze cells (every ``every``-th cell), as the paper's Fig. 5."""
    P, T, X, Y = W.shape
    pans, tilts = range(0, P, every), range(0, T, every)
    tile = np.full((len(tilts) * (X + 1), len(pans) * (Y + 1)), np.nan)
    for i, gp in enumerate(pans):
        for j, gt in enumerate(tilts):
            block = W[gp:gp + every, gt:gt + every].max(axis=(0, 1))  # x (rows) by y (columns)
            tile[j * (X + 1): j * (X + 1) + X, i * (Y + 1): i * (Y + 1) + Y] = block
    fig, ax = plt.subplots(figsize=(8, 6), layout="constrained")
    im = ax.imshow(tile, cmap="coolwarm", vmin=0, vmax=max(1e-6, float(np.nanmax(tile))), origin="lower")
    fig.colorbar(im, ax=ax, shrink=0.7, label="W")
    ax.set_xlabel("pan tiles (each: hand y)")
    ax.set_ylabel("tilt tiles (each: hand x)")
    ax.set_title("gaze -> hand map: hand-space tiles by gaze direction", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def reach_errors(report: dict, path: Path) -> Path:
    """Targets, final hand positions and gaze points on the table [cm] (the paper's Fig. 8), errors annotated."""
    fig, ax = plt.subplots(figsize=(6, 6), layout="constrained")
    for r in report["targets"]:
        t = np.array([r["target"]["x"], r["target"]["y"]]) * 100
        h = np.array(r["hand"]) * 100
        ax.plot(t[1], t[0], "k.", ms=8)
        ax.plot(h[1], h[0], "o", mfc="none", color="tab:blue")
        ax.plot([t[1], h[1]], [t[0], h[0]], "-", color="tab:blue", lw=0.6)
        if r["gaze_on_table"] is not None:
            g = np.array(r["gaze_on_table"]) * 100
            ax.plot(g[1], g[0], "x", color="tab:red")
        ax.annotate(f"{100 * r['error_m']:.1f}", (t[1], t[0]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("y [cm]")
    ax.set_ylabel("x [cm]")
    ax.invert_xaxis()  # +y is the robot's left: seen from behind the robot
    ax.set_aspect("equal")
    s = report["summary"]
    mean = s["mean_error_m"]
    ax.set_title(f"targets (black), hand (blue), gaze on table (red); mean error "
                 f"{'-' if mean is None else f'{100 * mean:.1f} cm'}", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
