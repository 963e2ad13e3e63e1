"""Building: the CLI, learned maps shipped in the unit or chosen by maps_path, maps saved at terminate, and the
benchmark entry (`lookreach bench --json --only fmu`)."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from brain.controller import Brain, BrainConfig
from brain.maps import load_maps, save_maps
from fmu.variables import retina_of
from lookreach.cli import main
from lookreach.interfaces import Observation

from .conftest import ROOT
from .inproc import Unit2

DT = 0.01


@pytest.fixture(scope="module")
def scaled_maps(tmp_path_factory):
    """A maps file whose gain map is 1.5 x the naive one (naive: what a brain that saw one image starts with)."""
    brain = Brain(BrainConfig())
    retina = retina_of(brain.config)
    brain.step(
        Observation(
            0.0, np.zeros(retina.shape, np.uint8), retina.intrinsics(np.pi / 3), np.zeros(2), np.zeros(7), np.zeros(3)
        )
    )
    path = tmp_path_factory.mktemp("maps") / "scaled.npz"
    save_maps(path, {"gain_map": 1.5 * brain.maps()["gain_map"]}, brain.maps_meta())
    return path


def _first_saccade(unit: Unit2, steps: int = 60) -> np.ndarray:
    rows = []
    for k in range(steps):
        unit.set_inputs(k)
        unit.step(k * DT, DT)
        rows.append([unit.output("head_velocity[1]"), unit.output("head_velocity[2]")])
    return np.array(rows)


@pytest.fixture(scope="module")
def naive_saccade(fmu2):
    with Unit2(fmu2) as u:
        return _first_saccade(u)


def test_maps_path_loads_learned_maps(fmu2, scaled_maps, naive_saccade):
    with Unit2(fmu2, maps_path=str(scaled_maps)) as u:
        scaled = _first_saccade(u)
    moving = np.abs(naive_saccade[:, 0]) > 0.1
    assert moving.sum() >= 5
    # the burst command is proportional to the gain read out of the map
    np.testing.assert_allclose(scaled[moving], 1.5 * naive_saccade[moving], rtol=1e-9)


def test_cli_builds_a_unit_that_ships_the_maps(tmp_path, capsys, scaled_maps, naive_saccade):
    assert main(["fmu", "build", "--fmi", "2", "--out", str(tmp_path), "--maps", str(scaled_maps)]) == 0
    path = tmp_path / "LookReachBrain.fmu"
    assert capsys.readouterr().out.strip() == str(path)
    with Unit2(path) as u:
        shipped = _first_saccade(u)
    moving = np.abs(naive_saccade[:, 0]) > 0.1
    np.testing.assert_allclose(shipped[moving], 1.5 * naive_saccade[moving], rtol=1e-9)


def test_cli_rejects_a_bad_maps_file(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    with pytest.raises(SystemExit) as exc:
        main(["fmu", "build", "--out", str(tmp_path / "out"), "--maps", str(bad)])
    assert exc.value.code == 2
    assert "not a readable lookreach maps file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # refused before the output folder was made


def test_cli_refuses_a_status_choice_before_making_the_output_folder(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fmu", "build", "--fmi", "3", "--bad-input", "discard", "--out", str(tmp_path / "a" / "b")])
    assert exc.value.code == 2
    assert "--bad-input discard is for FMI 2 only" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


def test_cli_builds_the_fmi3_unit(tmp_path):
    assert main(["fmu", "build", "--fmi", "3", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "LookReachBrain3.fmu").is_file()


def _dynamic_fmi2_symbols(library: bytes, tmp_path) -> set[str]:
    path = tmp_path / "lib.so"
    path.write_bytes(library)
    out = subprocess.run(["nm", "-D", "--defined-only", str(path)], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.split()[-1].startswith("fmi2")}


def test_the_fmi2_unit_has_a_front_library_for_every_fmi2_function(fmu2, tmp_path):
    with zipfile.ZipFile(fmu2) as z:
        front = z.read("binaries/linux64/LookReachBrain.so")
        inner = z.read("binaries/linux64/LookReachBrain_pythonfmu.so")
    inner_symbols = _dynamic_fmi2_symbols(inner, tmp_path)
    assert len(inner_symbols) >= 30  # FMI 2.0 co-simulation has 37 functions, model exchange ones aside
    assert _dynamic_fmi2_symbols(front, tmp_path) == inner_symbols


def test_the_discard_unit_is_pythonfmus_alone(fmu2_discard):
    with zipfile.ZipFile(fmu2_discard) as z:
        names = z.namelist()
    assert "binaries/linux64/LookReachBrain.so" in names
    assert not any("_pythonfmu" in n for n in names)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--fmi", "3", "--bad-input", "discard"], "--bad-input discard is for FMI 2 only"),
        (["--bad-input", "ignore"], "invalid choice: 'ignore'"),
    ],
)
def test_cli_rejects_bad_status_choices(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as exc:
        main(["fmu", "build", "--out", str(tmp_path), *args])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_a_missing_compiler_is_a_build_error_that_names_the_way_out(tmp_path, monkeypatch):
    from fmu.build import BuildError, build

    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(BuildError, match="--bad-input discard"):
        build(tmp_path / "out", fmi=2)
    assert not (tmp_path / "out" / "LookReachBrain.fmu").exists()


def test_maps_save_path_writes_the_learned_maps_at_terminate(fmu2, tmp_path):
    target = tmp_path / "learned.npz"
    u = Unit2(fmu2, maps_save_path=str(target))
    try:
        _first_saccade(u, steps=100)  # a saccade and its adaptation window
        assert not target.exists()
    finally:
        u.close()
    maps, _ = load_maps(target)
    brain = Brain(BrainConfig())
    brain.load_maps(target)  # the brain accepts it
    naive = Brain(BrainConfig())
    retina = retina_of(naive.config)
    naive.step(
        Observation(
            0.0, np.zeros(retina.shape, np.uint8), retina.intrinsics(np.pi / 3), np.zeros(2), np.zeros(7), np.zeros(3)
        )
    )
    # the gains adapted after the saccade's post-saccadic error
    assert not np.allclose(maps["gain_map"], naive.maps()["gain_map"])


def test_bench_reports_the_step_overhead():
    out = subprocess.run(
        [sys.executable, "-m", "lookreach.cli", "bench", "--json", "--quick", "--only", "fmu"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=240,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    figures = json.loads(out.stdout)["figures"]
    assert {"fmu.step_overhead", "fmu.do_step", "fmu.set_inputs", "fmu.host_period"} <= set(figures)
    ratio = figures["fmu.step_overhead"]
    assert ratio["unit"] == "ratio" and ratio["target"] == 1.3 and ratio["n"] >= 200
    assert ratio["baseline"] == {"name": "brain.step in-process", "median": 1.0}
    step = figures["fmu.do_step"]
    assert step["unit"] == "ms" and step["baseline"]["median"] > 0
    # the ratio is the two medians' quotient (up to the median of ratios vs ratio of medians), and sane
    assert 0.5 < ratio["median"] < 3.0
    assert ratio["median"] == pytest.approx(step["median"] / step["baseline"]["median"], rel=0.2)
