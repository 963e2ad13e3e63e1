"""``lookreach scene ...``: look at a scene through the robot's camera and from outside.

Only argparse is imported at module level; Pinocchio, Exudyn and OpenCV load inside the handler.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lookreach.argtypes import finite_float, path_arg

#: The shipped scenes' names, read from body/scenes/ (body.scene.shipped_scenes, without importing numpy here).
_SHIPPED = sorted(p.stem for p in (Path(__file__).resolve().parent / "scenes").glob("*.json"))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scene", help="scenes on CAREN's table (render, list)")
    scene_sub = p.add_subparsers(dest="scene_command", metavar="SUBCOMMAND")
    r = scene_sub.add_parser("render", help="write camera.png (the robot's view) and overview.png (outside view)")
    r.add_argument(
        "--scene",
        default="three",
        metavar="FILE_OR_NAME",
        help=f"a shipped scene name ({', '.join(_SHIPPED)}) or a scene JSON file (default: three)",
    )
    r.add_argument("--out", required=True, type=path_arg, metavar="DIR", help="output directory (created if missing)")
    r.add_argument(
        "--look-at",
        nargs=2,
        type=finite_float,
        metavar=("X", "Y"),
        help="point the camera at this table point first (default: the initial head posture)",
    )
    r.add_argument("--hand", nargs=2, type=finite_float, metavar=("X", "Y"), help="initial hand position on the table")
    r.set_defaults(func=_render)
    ls = scene_sub.add_parser("list", help="list the shipped scenes")
    ls.set_defaults(func=_list)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _list(args: argparse.Namespace) -> int:
    from body.scene import load_scene, shipped_scenes

    for name in shipped_scenes():
        scene = load_scene(name)
        print(f"{name:8s} {len(scene):3d} objects  {scene.description}")
    return 0


def _render(args: argparse.Namespace) -> int:
    from lookreach.cli import CliError, distinct_paths, output_folder

    try:
        from body.scene import SceneError, load_scene, scene_path

        scene = load_scene(args.scene)
    except SceneError as err:
        raise CliError(str(err)) from None
    images = {name: args.out / name for name in ("camera.png", "overview.png")}
    distinct_paths({f"--out's {n}": p for n, p in images.items()}, inputs={"--scene": scene_path(args.scene)})

    import cv2

    from body.overview import render_overview
    from body.robot import Body, BodyConfig

    config = BodyConfig() if args.hand is None else BodyConfig(initial_hand=tuple(args.hand))
    try:
        body = Body(config, scene=scene)
    except ValueError as err:
        raise CliError(str(err)) from None
    if args.look_at is not None:
        try:
            pan, tilt = body.kinematics.look_at((args.look_at[0], args.look_at[1], 0.0), body.head_q)
        except ValueError as err:  # a point behind the camera
            raise CliError(f"--look-at {args.look_at}: {err}") from None
        lo, hi = body.kinematics.lower[body.kinematics.head_index], body.kinematics.upper[body.kinematics.head_index]
        if not (lo[0] <= pan <= hi[0] and lo[1] <= tilt <= hi[1]):
            raise CliError(
                f"--look-at {args.look_at}: needs pan/tilt {pan:.2f}/{tilt:.2f} rad, beyond the head's range"
            )
        q = body.q.copy()
        q[body.kinematics.head_index] = (pan, tilt)
        body.multibody.set_state(q)
    output_folder(args.out, "--out")
    camera = body.render_camera()
    overview = render_overview(body)
    for name, img in (("camera.png", camera), ("overview.png", overview)):
        path = images[name]
        if not cv2.imwrite(str(path), cv2.cvtColor(img, cv2.COLOR_RGB2BGR)):
            raise CliError(f"could not write {path}")
        print(path)
    return 0
