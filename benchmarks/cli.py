"""``lookreach bench``."""

from __future__ import annotations

import argparse
import json
import platform
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="measure speed figures (medians, with same-run baselines)")
    p.add_argument("--json", action="store_true", help="print one JSON object {'figures': {...}} on stdout")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for smoke tests)")
    p.add_argument("--only", metavar="AREA", help="run only the benchmark areas whose name starts with AREA")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from benchmarks.runner import check_only, run_all
    from lookreach.cli import CliError

    try:
        check_only(args.only)
    except ValueError as err:
        raise CliError(f"--only: {err}") from None
    result = run_all(quick=args.quick, only=args.only)
    result["machine"] = {"python": platform.python_version(), "processor": platform.machine()}
    if args.json:
        json.dump(result, sys.stdout)
        sys.stdout.write("\n")
        return 0
    for name, fig in result["figures"].items():
        line = f"{name:40s} median {fig['median']:9.4f} {fig['unit']}  (n={fig['n']})"
        if "baseline" in fig:
            line += f"  baseline {fig['baseline']['name']}: {fig['baseline']['median']:.4f} {fig['unit']}"
            line += f"  x{fig['speedup_vs_baseline']:.1f}"
        if "target" in fig:
            line += f"  target {'>=' if fig.get('better') == 'higher' else '<='} {fig['target']}"
        print(line)
    return 0
