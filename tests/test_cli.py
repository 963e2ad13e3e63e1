"""The command line: help, bench JSON shape, demo output, and clear errors for bad arguments."""

import json
import subprocess
import sys

import pytest

from lookreach.cli import main


def test_help_lists_the_commands(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for command in ("demo", "bench"):
        assert command in out


def test_bad_argument_is_a_clear_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--no-such-flag"])
    assert exc.value.code == 2
    assert "--no-such-flag" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["body", "--listen", "garbage"], "expected <protocol>/<address>"),
        (["body", "--listen", "tcp/127.0.0.1:99999"], "port 0..65535"),
        (["brain", "--connect", "tcp/localhost"], "tcp/<host>:<port>"),
        (["run", "--body-endpoint", "127.0.0.1:7447"], "expected <protocol>/<address>"),
        (["bench", "--only", "nothing"], "no benchmark area starts with 'nothing'"),
        (["body", "--listen", "tcp/::1:7447"], "IPv6 host goes in brackets"),
        (["body", "--listen", "TCP/127.0.0.1:7447"], "expected <protocol>/<address>"),
        (["body", "--listen", "tcp/localhost:\u0663"], "port 0..65535"),
        # Bad numbers, refused when the arguments are parsed; each of these used to start (a traceback from
        # numpy's seeding, a body running for ever on --duration nan, a node that stopped at once on --steps -1,
        # the whole bench on --only '').
        (["demo", "--seed", "-1", "--fields-only"], "argument --seed: expected an integer seed in 0.."),
        (["demo", "--saccades", "0"], "argument --saccades: expected a number of saccades in 1..100,000, got 0"),
        (["learn-look", "--seed", "2147483648", "--out", "o", "--report", "r.json"], "argument --seed"),
        (["reach", "--maps", "m", "--targets", "t", "--report", "r", "--seed", "x"], "argument --seed"),
        (["body", "--duration", "nan"], "argument --duration: expected a positive number, got nan"),
        (["body", "--steps", "-1"], "argument --steps: expected a positive integer, got -1"),
        (["body", "--lease-ms", "0"], "argument --lease-ms: expected a positive integer, got 0"),
        (["body", "--command-timeout", "inf"], "argument --command-timeout: expected a positive number"),
        (["brain", "--telemetry-every", "-1"], "argument --telemetry-every: expected an integer >= 0, got -1"),
        (["brain", "--seed", "-3"], "argument --seed"),
        (["run", "--steps", "0"], "argument --steps: expected a positive integer, got 0"),
        (["scene", "render", "--out", "x", "--look-at", "nan", "0"], "argument --look-at: expected a finite number"),
        (["obstacle", "--maps", "m", "--report", "r", "--target", "0.6", "inf"], "argument --target"),
        (["bench", "--only", ""], "no benchmark area starts with ''"),
        # A namespace that is no key prefix, and a log level logging does not have: refused before a node starts
        # (they used to be a traceback from the node, and an unknown level silently INFO).
        (["body", "--ns", ""], "argument --ns: namespace must not be empty"),
        (["brain", "--ns", "a//b"], "argument --ns: invalid namespace 'a//b'"),
        (["run", "--ns", "lab/*"], "argument --ns: invalid namespace"),
        (["body", "--log-level", "nonsense"], "argument --log-level: invalid choice: 'NONSENSE'"),
        (["run", "--log-level", "BASIC_FORMAT"], "argument --log-level: invalid choice"),
        # A learning grid whose goals would not fit in memory (or in a day): refused with its range.
        (["learn", "--grid", "1e-5", "--out", "m.npz", "--report", "r.json"], "--grid: expected a spacing in [0.05"),
        (["learn", "--grid", "0.5", "--out", "m.npz", "--report", "r.json"], "--grid: expected a spacing in [0.05"),
        (["brain", "--option", 'goals={"a": 1, "a": 2}'], "--option goals: key 'a' appears twice"),  # was a string
    ],
)
def test_bad_arguments_are_clear_errors(capsys, argv, expected):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert expected in capsys.readouterr().err


def test_a_good_endpoint_passes():
    from bridge.cli import endpoint

    for text in (
        "tcp/127.0.0.1:7447",
        "tcp/[::1]:7447",
        "udp/0.0.0.0:0",
        "unixsock-stream//tmp/z.sock",
        "tcp/localhost:7447?iface=lo",
    ):
        assert endpoint(text) == text


def test_bench_json_has_the_documented_shape():
    proc = subprocess.run(
        [sys.executable, "-m", "lookreach.cli", "bench", "--json", "--quick", "--only", "dnf"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    result = json.loads(proc.stdout)
    figs = result["figures"]
    assert "dnf.field2d_100x100.step" in figs
    for fig in figs.values():
        assert fig["median"] > 0 and fig["unit"] == "ms" and fig["n"] > 0
        assert fig["baseline"]["median"] > 0


def test_demo_writes_its_figure_and_measured_regimes(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--fields-only"]) == 0
    assert (tmp_path / "field_regimes.png").stat().st_size > 10_000
    summary = json.loads((tmp_path / "field_regimes.json").read_text())
    assert summary["detection"] == {"peaks_with_input": 1, "peaks_after_removal": 0}
    assert summary["selection"]["peaks_with_input"] == 1
    assert summary["memory"] == {"peaks_with_input": 1, "peaks_after_removal": 1}


def test_run_refuses_a_bad_scene_before_either_process_starts(tmp_path, capsys, monkeypatch):
    import bridge.launcher

    monkeypatch.setattr(bridge.launcher, "launch", lambda cfg: pytest.fail("the processes were launched"))
    scene = tmp_path / "bad.json"
    scene.write_bytes(b"\xff\xfe not text")
    with pytest.raises(SystemExit) as exc:
        main(["run", "--scene", str(scene), "--steps", "1"])
    assert exc.value.code == 2
    assert "is not UTF-8 text" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--body-factory", "no_such_module_here:make"], "--body-factory: No module named 'no_such_module_here'"),
        (["--body-factory", "os:no_such_function"], "--body-factory: module 'os' has no attribute"),
        (["--body-factory", "os.getcwd"], "--body-factory: spec 'os.getcwd' must look like"),
        (["--controller", "no_such_controller"], "--controller: unknown controller 'no_such_controller'; available:"),
        (["--controller", "no_such_module_here:make"], "--controller: No module named 'no_such_module_here'"),
    ],
)
def test_run_refuses_a_factory_that_does_not_import_before_either_process_starts(capsys, monkeypatch, args, expected):
    import bridge.launcher

    monkeypatch.setattr(bridge.launcher, "launch", lambda cfg: pytest.fail("the processes were launched"))
    with pytest.raises(SystemExit) as exc:
        main(["run", *args, "--steps", "1"])
    assert exc.value.code == 2
    assert expected in capsys.readouterr().err


def test_log_levels_are_taken_in_any_case():
    import argparse

    from bridge.cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    assert parser.parse_args(["body", "--log-level", "debug"]).log_level == "DEBUG"


@pytest.mark.parametrize(
    ("factory", "expected"),
    [
        ("no_such_module_here:make", "No module named 'no_such_module_here'"),
        ("os:getcwd", "takes no keyword arguments"),
        ("builtins:dict", "builtins:dict built a dict, which has no reset(), step(), scene"),
        ("notacolon", "spec 'notacolon' must look like 'package.module:name'"),
    ],
)
def test_a_body_factory_that_does_not_build_is_a_clear_error(capsys, factory, expected):
    with pytest.raises(SystemExit) as exc:
        main(["body", "--body-factory", factory, "--duration", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "cannot build the body" in err and expected in err, err


def test_a_listen_endpoint_in_use_is_a_clear_error(capsys):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(SystemExit) as exc:
            main(["body", "--listen", f"tcp/127.0.0.1:{port}", "--duration", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--listen / --connect: cannot open the Zenoh session" in err and str(port) in err, err


@pytest.mark.parametrize("command", [["scene", "render"], ["fmu", "build"]])
def test_an_output_folder_that_is_a_file_is_a_clear_error(tmp_path, capsys, command):
    target = tmp_path / "afile"
    target.write_text("mine")
    with pytest.raises(SystemExit) as exc:
        main([*command, "--out", str(target)])
    assert exc.value.code == 2
    assert "--out:" in capsys.readouterr().err
    assert target.read_text() == "mine"


def test_every_learn_look_run_defaults_to_the_same_number_of_saccades():
    """learn without --gains used to learn to look with half the saccades of learn-look and the demo, and its maps
    reached a corner 5.3 cm off on seed 3."""
    from experiments.learn_look import LearnLookConfig
    from lookreach.cli import build_parser

    parser = build_parser()
    defaults = {
        "learn-look": parser.parse_args(["learn-look", "--out", "o", "--report", "r.json"]).saccades,
        "learn": parser.parse_args(["learn", "--out", "m.npz", "--report", "r.json"]).saccades,
        "demo": parser.parse_args(["demo"]).saccades,
    }
    assert set(defaults.values()) == {LearnLookConfig().saccades}, defaults
