"""A reach with learned maps: over the bus (brain and body as two processes in lockstep on 127.0.0.1) and with the
co-simulation master (the FMI 2.0 unit + the body in this process) the hand ends at the same place.

The maps are learned quickly in process (two look-and-learn acts, naive saccade gains) and saved; both runs load the
file. Over the bus (tests/fmu/bus_reach.py, in its own process) the brain starts in mode ``reach`` with the cue of the
target's colour (the options of ``lookreach brain``); ``experiments.reach.run_reach`` then sends the same mode again
(no change) and adds the object, which appears in some period that the bus's free-running lockstep does not fix in
advance: a subscriber on the camera images finds the first image showing it, and the master adds the object so that
it appears in the same period. With that, lockstep is deterministic and both runs compute the same thing: the final
hand positions are compared (within 1 cm, the issue's requirement; here they are identical).
Reaching accuracy itself is not tested here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from body.scene import NAMED_COLOURS
from brain.controller import Brain, BrainConfig
from brain.perception import hue_of_rgb
from experiments.reach import ReachConfig, run_learn, run_reach
from experiments.rig import InProcessRig
from fmu.master import MasterRig

from .bus_reach import COLOUR, SEED, TARGET, WARMUP
from .conftest import ROOT

GOALS = [(0.6, 0.0), (0.6, 0.1)]  # two learning acts, 10 cm apart (TARGET lies between them)


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    brain = Brain(BrainConfig(seed=SEED))
    rig = InProcessRig(brain)
    brain.set_learning_goals(GOALS)
    report = run_learn(rig)
    assert report["summary"]["n"] == len(GOALS)
    path = tmp_path_factory.mktemp("reach_maps") / "maps.npz"
    rig.save_maps(path)
    return path


@pytest.fixture(scope="module")
def bus_reach(fmu2, maps, tmp_path_factory):
    """(run_reach's report, stamp of the first image showing the object [ns], whether that stamp is exact).

    The bus's brain runs the code the unit carries (``brain`` and ``lookreach`` from the unit's resources; ``body``,
    ``bridge`` and ``experiments`` from this checkout): both it and the brain the master's unit uses in this process
    are copies taken at the start of the test session, so a checkout edited while the tests run cannot give the two
    runs different brains."""
    work = tmp_path_factory.mktemp("bus_reach")
    with zipfile.ZipFile(fmu2) as z:
        z.extractall(work / "unit", [n for n in z.namelist() if n.startswith("resources/")])
    out = work / "bus.json"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(work / "unit" / "resources"), str(ROOT)]))
    # cwd: a folder without packages (the body and brain processes put their cwd first on sys.path)
    proc = subprocess.Popen(
        [sys.executable, str(Path(__file__).with_name("bus_reach.py")), str(maps), str(out)],
        cwd=work,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:  # on SIGTERM the helper closes its rig, which stops body and brain
            proc.terminate()
            try:
                proc.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.communicate()
    assert proc.returncode == 0, stderr[-3000:]
    doc = json.loads(out.read_text())
    assert doc["brain_from"].startswith(str(work / "unit" / "resources"))
    return doc["report"], doc["first_ns"], doc["exact"]


@pytest.fixture(scope="module")
def master_reach(fmu2, maps, bus_reach):
    _, first_ns, _ = bus_reach
    hue = hue_of_rgb(NAMED_COLOURS[COLOUR])
    with MasterRig(fmu2, mode="reach", cue_hue=hue, parameters={"maps_path": str(maps), "seed": SEED}) as rig:
        dt = rig.body.config.dt
        # run_reach adds the object before its first step: it shows in the observation after that step.
        for _ in range(round(first_ns * 1e-9 / dt) - 1):
            rig.step()
        return run_reach(rig, ReachConfig(targets=(TARGET,), colour=COLOUR))


def test_the_master_reaches_where_the_bus_run_reaches(bus_reach, master_reach):
    bus, first_ns, exact = bus_reach
    bus_t, master_t = bus["targets"][0], master_reach["targets"][0]
    assert bus_t["reached"] and master_t["reached"]
    # a real reach: from the object's appearance to the reach's CoS the hand moved from its start to the object
    assert master_t["time_s"] > 0.5
    difference = float(np.hypot(*(np.subtract(bus_t["hand"], master_t["hand"]))))
    print(
        f"bus vs master final hand: {difference:.3g} m apart (object first seen at {first_ns * 1e-9:.2f} s, "
        f"exact: {exact}); to the target {bus_t['error_m']:.3f} m"
    )
    assert difference < 0.01, (bus_t, master_t)
    if exact:  # the object's first period is known exactly: lockstep gives the very same reach
        for key in ("hand", "hand_target_m", "gaze_on_table"):
            assert master_t[key] == bus_t[key], key


def test_the_object_appeared_after_the_warm_up(bus_reach):
    _, first_ns, _ = bus_reach
    assert first_ns >= WARMUP * 10_000_000
