"""Figures of the reaching experiments: intention time course (Fig. 7), map tiles (Fig. 5), errors (Figs. 6, 8)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CURVES = (
    ("org.learn", "look and learn", "tab:green"),
    ("org.move_hand", "move hand", "tab:blue"),
    ("org.move_head", "look at hand", "tab:red"),
    ("org.learn_window", "learning window", "tab:orange"),
)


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
            block = W[gp : gp + every, gt : gt + every].max(axis=(0, 1))  # x (rows) by y (columns)
            tile[j * (X + 1) : j * (X + 1) + X, i * (Y + 1) : i * (Y + 1) + Y] = block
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
    ax.set_title(
        f"targets (black), hand (blue), gaze on table (red); mean error "
        f"{'-' if mean is None else f'{100 * mean:.1f} cm'}",
        fontsize=9,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _table_axes(ax) -> None:
    ax.set_xlabel("y [cm]")
    ax.set_ylabel("x [cm]")
    ax.invert_xaxis()  # +y is the robot's left: seen from behind the robot
    ax.set_aspect("equal")


def error_map(report: dict, path: Path, nodes=()) -> Path:
    """Reaching error over the workspace (the paper's Fig. 6): one square per test target coloured by the error,
    the learning nodes as crosses; targets not reached are hatched grey."""
    fig, ax = plt.subplots(figsize=(6.4, 5.6), layout="constrained")
    rows = report["targets"]
    xy = np.array([[r["target"]["x"], r["target"]["y"]] for r in rows]) * 100
    err = np.array([100 * r["error_m"] if r["reached"] else np.nan for r in rows])
    xs = np.unique(xy[:, 0])
    step = float(np.min(np.diff(xs))) if len(xs) > 1 else 5.0
    norm = matplotlib.colors.Normalize(0.0, max(5.0, float(np.nanmax(err, initial=0.0))))
    cmap = plt.get_cmap("magma_r")
    for (x, y), e in zip(xy, err, strict=True):
        style = dict(fc=cmap(norm(e)), ec="w") if np.isfinite(e) else dict(fc="0.8", hatch="//", ec="0.5")
        ax.add_patch(plt.Rectangle((y - step / 2, x - step / 2), step, step, **style))
    ax.set_xlim(xy[:, 1].min() - step, xy[:, 1].max() + step)
    ax.set_ylim(xy[:, 0].min() - step, xy[:, 0].max() + step)
    sc = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sc, ax=ax, shrink=0.8, label="reaching error [cm]")
    if len(nodes):
        n = np.asarray(nodes, float) * 100
        ax.plot(n[:, 1], n[:, 0], "+", color="tab:cyan", ms=9, mew=1.5, label="learning nodes")
        ax.legend(fontsize=8, loc="lower left")
    _table_axes(ax)
    s = report["summary"]
    mean, peak = s["mean_error_m"], s["max_error_m"]
    mean = "-" if mean is None else f"{100 * mean:.1f}"
    peak = "-" if peak is None else f"{100 * peak:.1f}"
    ax.set_title(f"error map: {s['reached']}/{s['n']} reached, mean {mean} cm, max {peak} cm", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def precision_scatter(report: dict, path: Path) -> Path:
    """Looking and reaching precision (the paper's Fig. 8): per target the final hand position and the gaze point on
    the table relative to the target [cm], all targets around one origin, with the 2 cm and 5 cm circles."""
    fig, ax = plt.subplots(figsize=(5.6, 5.6), layout="constrained")
    hand, gaze = [], []
    for r in report["targets"]:
        t = np.array([r["target"]["x"], r["target"]["y"]])
        if r["reached"]:
            hand.append((np.array(r["hand"]) - t) * 100)
        if r["gaze_on_table"] is not None:
            gaze.append((np.array(r["gaze_on_table"]) - t) * 100)
    hand, gaze = np.array(hand).reshape(-1, 2), np.array(gaze).reshape(-1, 2)
    ax.plot(gaze[:, 1], gaze[:, 0], "x", color="tab:red", alpha=0.7, label=f"gaze on table ({len(gaze)})")
    ax.plot(hand[:, 1], hand[:, 0], "o", mfc="none", color="tab:blue", label=f"hand ({len(hand)})")
    for radius, style in ((2, ":"), (5, "--")):
        a = np.linspace(0, 2 * np.pi, 200)
        ax.plot(radius * np.cos(a), radius * np.sin(a), style, color="k", lw=0.8)
        ax.annotate(f"{radius} cm", (0, radius), fontsize=7, xytext=(2, 2), textcoords="offset points")
    ax.plot(0, 0, "k+", ms=12)
    lim = max(6.0, float(np.max(np.abs(np.concatenate([hand, gaze])), initial=0)) + 0.5)
    ax.set_xlim(lim, -lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("y - target y [cm]")
    ax.set_ylabel("x - target x [cm]")
    ax.legend(fontsize=8, loc="lower left")
    med_h = float(np.median(np.hypot(*hand.T))) if len(hand) else float("nan")
    med_g = float(np.median(np.hypot(*gaze.T))) if len(gaze) else float("nan")
    ax.set_title(f"around each target: hand median {med_h:.1f} cm, gaze median {med_g:.1f} cm", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sequence(report: dict, objects, path: Path) -> Path:
    """An autonomous sequence (the paper's Fig. 9): the scene's objects in their colours, the hand at the end of each
    reach numbered in the order the system chose, lines to the nearest object, and the gaze points."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5), layout="constrained", width_ratios=(1.2, 1))
    names = {}
    for obj in objects:
        x, y = (np.array(obj.position) * 100).tolist()
        names[obj.name] = (x, y)
        ax.plot(y, x, "o", ms=16, color=np.array(obj.colour) / 255, mec="k")
        ax.annotate(obj.name, (y, x), fontsize=7, xytext=(0, -16), textcoords="offset points", ha="center")
    for r in report["reaches"]:
        h = np.array(r["hand"]) * 100
        ox, oy = names[r["nearest"]]
        ax.plot([h[1], oy], [h[0], ox], "-", color="tab:blue", lw=0.6)
        ax.plot(h[1], h[0], "s", mfc="none", color="tab:blue", ms=6)
        ax.annotate(
            str(r["index"] + 1), (h[1], h[0]), fontsize=8, xytext=(4, 4), textcoords="offset points", color="tab:blue"
        )
        if r.get("gaze_on_table") is not None:
            g = np.array(r["gaze_on_table"]) * 100
            ax.plot(g[1], g[0], "x", color="tab:red")
    _table_axes(ax)
    ax.set_xlim(35, -35)  # the workspace, x in [40, 80] cm, y in [-30, 30] cm, with a margin
    ax.set_ylim(35, 85)
    ax.set_title("objects, hand at each reach (numbered in the chosen order, blue), gaze (red)", fontsize=9)
    idx = [r["index"] + 1 for r in report["reaches"]]
    err = [100 * r["error_m"] for r in report["reaches"]]
    bx.bar(
        idx, err, color=[np.array(_colour_of(objects, r["nearest"])) / 255 for r in report["reaches"]], edgecolor="k"
    )
    for i, r in zip(idx, report["reaches"], strict=True):
        bx.annotate(
            r["nearest"], (i, 0), fontsize=6, rotation=90, xytext=(0, 3), textcoords="offset points", ha="center"
        )
    bx.axhline(5.0, color="k", ls="--", lw=0.8)
    bx.set_xlabel("reach (in the chosen order)")
    bx.set_ylabel("hand to nearest object [cm]")
    s = report["summary"]
    counts = list(s["per_object"].values()) or [0]
    bx.set_title(
        f"{s['n']} reaches among {len(s['per_object'])} objects, each chosen {min(counts)} to {max(counts)} times",
        fontsize=9,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _colour_of(objects, name: str):
    return next((o.colour for o in objects if o.name == name), (128, 128, 128))
