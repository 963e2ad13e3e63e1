"""``lookreach run`` supervises a body and a brain; the CLI stays light."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

from conftest import ENTRY, ROOT, SCRIPTED, body_factory, env, free_port, wait_until


def _run_args(*extra: str) -> list[str]:
    args = [
        "run",
        "--body-endpoint",
        f"tcp/127.0.0.1:{free_port()}",
        "--brain-endpoint",
        f"tcp/127.0.0.1:{free_port()}",
        "--controller",
        SCRIPTED,
    ]
    factory = body_factory()
    if factory:
        args += ["--body-factory", factory]
    return args + list(extra)


def _child_pids(proc) -> dict[str, int]:
    m = re.search(r"body pid (\d+), brain pid (\d+)", proc.log())
    return {"body": int(m.group(1)), "brain": int(m.group(2))} if m else {}


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    # a zombie not yet reaped by its (exited) parent counts as gone
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] == "Z"
    except OSError:
        return True


def test_run_finishes_a_lockstep_run(procs):
    run = procs.start("run", _run_args("--steps", "60"))
    assert run.popen.wait(60) == 0, run.log()[-3000:]
    assert "body finished its run" in run.log()
    assert all(_gone(pid) for pid in _child_pids(run).values())


def test_run_reports_a_dead_child_and_stops_the_other(procs):
    run = procs.start("run", _run_args("--mode", "realtime"))
    wait_until(lambda: "brain appeared" in run.log() and "body appeared" in run.log(), 30, "both up", [run])
    pids = _child_pids(run)
    os.kill(pids["body"], signal.SIGKILL)
    assert run.popen.wait(20) == 1
    assert re.search(r"body \(pid \d+\) exited with status -9", run.log())
    wait_until(lambda: _gone(pids["brain"]), 10, "the brain to be stopped")


def test_ctrl_c_stops_both_cleanly(procs):
    run = procs.start("run", _run_args("--mode", "realtime"))
    wait_until(lambda: "brain appeared" in run.log() and "body appeared" in run.log(), 30, "both up", [run])
    pids = _child_pids(run)
    run.popen.send_signal(signal.SIGINT)
    assert run.popen.wait(20) == 0, run.log()[-3000:]
    log = run.log()
    assert "body node closed" in log and "brain node closed" in log and "Traceback" not in log
    assert all(_gone(pid) for pid in pids.values())


def test_help_is_fast_and_does_not_import_zenoh():
    code = (
        "import sys, time; t = time.perf_counter(); from lookreach.cli import build_parser; "
        "p = build_parser(); h = p.format_help(); "
        "print('zenoh' in sys.modules, all(c in h for c in ('body', 'brain', 'run')), time.perf_counter() - t)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env(), cwd=ROOT, timeout=60)
    zenoh_loaded, has_commands, seconds = out.stdout.split()
    assert zenoh_loaded == "False" and has_commands == "True", out.stderr
    assert float(seconds) < 2.0


def test_bad_options_exit_with_a_message():
    t = time.monotonic()
    out = subprocess.run(
        [sys.executable, *ENTRY, "brain", "--controller", "no_such_brain"],
        capture_output=True,
        text=True,
        env=env(),
        cwd=ROOT,
        timeout=60,
    )
    assert out.returncode == 2 and "unknown controller 'no_such_brain'" in out.stderr
    assert time.monotonic() - t < 20
