"""Both units leave their host's heap intact at exit: under valgrind's memcheck, no invalid access from pythonfmu's
``finalizePythonInterpreter`` (without fmu/exit_guard.py it reads - and releases - a freed block in every run, and
the host aborts now and then with "corrupted double-linked list")."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys

import pytest

from .conftest import HOSTS, host_env

pytestmark = pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")


def test_no_host_touches_freed_memory_at_exit(units, tmp_path):
    jobs = {}
    for host, fmi in (("fmpy", 2), ("fmpy3", 3)):
        log = tmp_path / f"{host}.valgrind"
        env = host_env(host) | {"PYTHONMALLOC": "malloc"}  # valgrind sees every Python allocation
        cmd = [
            "valgrind",
            "--tool=memcheck",
            "--num-callers=30",
            f"--log-file={log}",
            sys.executable,
            "-P",
            str(HOSTS),
            host,
            str(units[fmi]),
            str(tmp_path / f"{host}.json"),
            "--steps",
            "0",
        ]
        jobs[host] = (
            subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True),
            log,
        )
    try:
        for host, (proc, log) in jobs.items():
            _, stderr = proc.communicate(timeout=600)
            assert proc.returncode == 0, f"{host} exited with {proc.returncode}: {stderr[-2000:]}"
            report = log.read_text()
            assert "ERROR SUMMARY" in report, report[-2000:]
            # One memcheck error per block of lines starting "==pid== Invalid ..." up to the next blank record.
            errors = re.split(r"==\d+== \n", report)
            bad = [e for e in errors if re.search(r"Invalid (read|write|free)", e) and "finalizePythonInterpreter" in e]
            assert not bad, f"{host}: {bad[0][:3000]}"
    finally:
        for proc, _ in jobs.values():
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
