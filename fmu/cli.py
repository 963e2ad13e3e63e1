"""``lookreach fmu build``; pythonfmu / pythonfmu3 are imported inside the handler (``lookreach --help`` stays fast)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fmu", help="export the brain as an FMU (FMI 2.0 / 3.0 co-simulation)")
    fsub = p.add_subparsers(dest="fmu_command", metavar="SUBCOMMAND")
    b = fsub.add_parser("build", help="build DIR/LookReachBrain.fmu (FMI 2.0) or DIR/LookReachBrain3.fmu (FMI 3.0)")
    b.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (default 2)")
    b.add_argument("--out", metavar="DIR", default=".", help="output folder (default: the current one)")
    b.add_argument("--maps", metavar="FILE", help="learned maps (.npz from Brain.save_maps) to ship as the default")
    b.add_argument(
        "--bad-input",
        choices=("error", "discard"),
        default="error",
        help="status of a rejected call: error (fmi2Error / fmi3Error, default) or discard (FMI 2 only: "
        "fmi2OK from the call, logged, and fmi2Discard from the next step; for hosts that abort on "
        "fmi2Error, such as libcosim)",
    )
    b.add_argument("--validate", action="store_true", help="run fmpy's validation on the result (slow for FMI 2)")
    b.set_defaults(func=_build)
    p.set_defaults(func=lambda args: p.print_help() or 2)


def _build(args: argparse.Namespace) -> int:
    from fmu.build import BuildError, build
    from lookreach.cli import CliError, output_folder

    try:
        result = build(
            args.out,
            fmi=args.fmi,
            maps=args.maps,
            bad_input=args.bad_input,
            make_folder=lambda path: output_folder(path, "--out"),
        )
    except BuildError as err:
        raise CliError(str(err)) from None
    print(result.path)
    if args.validate:
        from fmpy.validation import validate_fmu

        problems = validate_fmu(str(result.path))
        for problem in problems:
            print(f"validation: {problem}")
        if problems:
            raise CliError(f"{result.path}: {len(problems)} validation problem(s)")
    return 0
