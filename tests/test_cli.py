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
    ],
)
def test_bad_endpoints_and_areas_are_clear_errors(capsys, argv, expected):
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
