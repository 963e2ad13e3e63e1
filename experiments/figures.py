"""Figures of the experiments (PNG, matplotlib without a display)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def saccade_errors(report: dict, path: Path) -> Path:
    rec = report["saccades"]
    err = np.array([r["error_deg"] for r in rec])
    pred = np.array([r["prediction_error_deg"] for r in rec])
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    ax.plot(np.arange(1, err.size + 1), err, ".", color="tab:blue", alpha=0.6, label="post-saccadic error")
    if err.size >= 5:
        k = min(10, err.size)
        run = np.array([np.median(err[max(0, i - k + 1) : i + 1]) for i in range(err.size)])
        ax.plot(np.arange(1, err.size + 1), run, "-", color="tab:blue", label=f"running median ({k})")
    ax.plot(
        np.arange(1, pred.size + 1), pred, "x", color="tab:red", alpha=0.5, ms=4, label="|predicted - reached gaze|"
    )
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel("saccade")
    ax.set_ylabel("error [deg]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    s = report["summary"]
    ax.set_title(
        f"gain adaptation: median error {s['initial_median_error_deg']:.2f} deg (first {s['window']}) -> "
        f"{s['final_median_error_deg']:.2f} deg (last {s['window']})",
        fontsize=9,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def gain_map(W: np.ndarray, naive: tuple[float, float], path: Path) -> Path:
    """W[k, j, rx, ry, gp, gt] relative to the naive gains: retina tiles at each gaze cell (as the paper's Fig. 5).

    Panels: pan from image x, tilt from image y (the diagonal, naive = 1), tilt from image x (the coupling a
    pan-tilt head needs; naive = 0) and, in a map with quadratic terms (brain.gain_map), tilt from x^2 / s (the
    curvature of a pan seen by a camera that looks down; naive = 0)."""
    panels = (("pan from x", 0, 0, naive[0]), ("tilt from y", 1, 1, naive[1]), ("tilt from x", 1, 0, naive[1]))
    if W.shape[1] > 2:
        panels += (("tilt from x^2/s", 1, 2, naive[1]),)
    _, _, RX, RY, GP, GT = W.shape
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.2), layout="constrained")
    for ax, (title, k, j, scale) in zip(axes, panels, strict=True):
        tiles = np.full((GT * (RY + 1), GP * (RX + 1)), np.nan)
        for p in range(GP):
            for t in range(GT):
                tiles[t * (RY + 1) : t * (RY + 1) + RY, p * (RX + 1) : p * (RX + 1) + RX] = (
                    W[k, j, :, :, p, t].T / scale
                )
        im = ax.imshow(tiles, cmap="viridis", origin="upper")
        ax.set_title(f"gain {title} / naive: retina tiles per head cell", fontsize=9)
        ax.set_xlabel("head pan cell (tiles)")
        ax.set_ylabel("head tilt cell (tiles)")
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def saccade_profile(trace: list[dict], snapshots: dict[str, np.ndarray] | None, path: Path) -> Path:
    """One saccade: head velocity (from the joint angles), burst-generator nodes, and field snapshots."""
    t = np.array([r["t"] for r in trace])
    q = np.array([r["head_q"] for r in trace])
    v = np.gradient(q, t, axis=0) if len(t) > 2 else np.zeros_like(q)
    n_snap = len(snapshots or {})
    fig = plt.figure(figsize=(11, 4.2 + (2.6 if n_snap else 0)), layout="constrained")
    grid = fig.add_gridspec(2 if n_snap else 1, max(n_snap, 2))
    ax = fig.add_subplot(grid[0, : max(n_snap, 2) // 2])
    ax.plot(t, v[:, 0], label="pan velocity")
    ax.plot(t, v[:, 1], label="tilt velocity")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("rad/s")
    ax.legend(fontsize=8)
    ax.set_title("head velocity (the scaled burst)", fontsize=9)
    ax2 = fig.add_subplot(grid[0, max(n_snap, 2) // 2 :])
    for name in ("trigger", "opn", "ebn", "ibn", "sbg_done", "adapt", "eof"):
        key = f"look.{name}"
        if key in trace[0]:
            ax2.plot(t, [r[key] for r in trace], label=name)
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("f(u)")
    ax2.legend(fontsize=7, ncol=4)
    ax2.set_title("saccadic burst generator and fixation nodes", fontsize=9)
    for i, (name, arr) in enumerate((snapshots or {}).items()):
        a = fig.add_subplot(grid[1, i])
        a.imshow(arr.T, origin="upper", cmap="RdBu_r", vmin=-np.max(np.abs(arr)), vmax=np.max(np.abs(arr)))
        a.set_title(name, fontsize=8)
        a.set_xticks([])
        a.set_yticks([])
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
