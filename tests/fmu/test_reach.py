"""A reach with learned maps: over the bus (brain and body as two processes in lockstep on 127.0.0.1) and with the
co-simulation master (the FMI 2.0 unit + the body in this process) the hand ends at the same place.

The maps are learned quickly in process (two look-and-learn acts, naive saccade gains) and saved; both runs load the
file. Over the bus the brain starts in mode ``reach`` with the cue of the target's colour (the options of
``lookreach brain``); ``experiments.reach.run_reach`` then sends the same mode again (no change) and adds the object,
which appears in some period that the bus's free-running lockstep does not fix in advance: a subscriber on the camera
images finds the first image showing it, and the master adds the object so that it appears in the same period. With
that, lockstep is deterministic and both runs compute the same thing: the final hand positions are compared (within
1 cm, the issue's requirement; here they are identical). Reaching accuracy itself is not tested here.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from body.scene import NAMED_COLOURS
from brain.controller import Brain, BrainConfig
from brain.perception import hue_of_rgb
from experiments.reach import ReachConfig, run_learn, run_reach
from experiments.rig import BusRig, InProcessRig
from fmu.master import MasterRig

GOALS = [(0.6, 0.0), (0.6, 0.1)]  # two learning acts, 10 cm apart
TARGET = (0.6, 0.05)  # between them
COLOUR = "red"
SEED = 0
WARMUP = 50  # periods over the bus before the object is added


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


class FirstSight:
    """Camera images on the bus: the stamp of the first one that shows the red object (and whether the image of the
    period before it was seen too, without the object)."""

    def __init__(self, rig: BusRig):
        from bridge.codecs import decode_image

        self._decode = decode_image
        self.lock = threading.Lock()
        self.seen: dict[int, bool] = {}
        self.sub = rig.session.declare_subscriber(rig.keys.image, self._on_image)

    def _on_image(self, sample) -> None:
        try:
            stamp, image = self._decode(sample.payload.to_bytes(), None)
        except Exception:  # noqa: BLE001 - not ours to judge; a missing image shows as a gap
            return
        rgb = image.astype(np.int16)
        red = (rgb[..., 0] > 80) & (rgb[..., 0] > 2 * rgb[..., 1]) & (rgb[..., 0] > 2 * rgb[..., 2])
        with self.lock:
            self.seen[stamp] = bool(red.sum() >= 4)

    def first(self, dt_ns: int) -> tuple[int, bool]:
        with self.lock:
            stamps = sorted(s for s, red in self.seen.items() if red)
            assert stamps, "no camera image showed the object"
            first = stamps[0]
            # the body starts on an empty table: the image at t = 0 has no object even if this subscriber missed it
            return first, self.seen.get(first - dt_ns, first - dt_ns != 0) is False

    def close(self) -> None:
        self.sub.undeclare()


@pytest.fixture(scope="module")
def bus_reach(maps):
    hue = hue_of_rgb(NAMED_COLOURS[COLOUR])
    with BusRig(seed=SEED, brain_options={"maps": str(maps), "mode": "reach", "cue_hue": hue}) as rig:
        sight = FirstSight(rig)
        try:
            # Let the brain run in mode reach on the empty table for a while first, so that the object appears at
            # a period well into the run (the master has to reproduce that schedule).
            deadline = time.monotonic() + 60.0
            while rig.control("body/status")["steps"] < WARMUP and time.monotonic() < deadline:
                time.sleep(0.05)
            report = run_reach(rig, ReachConfig(targets=(TARGET,), colour=COLOUR))
            dt_ns = round(0.01 * 1e9)
            first, exact = sight.first(dt_ns)
        finally:
            sight.close()
    return report, first, exact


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
    bus, _, exact = bus_reach
    bus_t, master_t = bus["targets"][0], master_reach["targets"][0]
    assert bus_t["reached"] and master_t["reached"]
    # a real reach: from the object's appearance to the reach's CoS the hand moved from its start to the object
    assert master_t["time_s"] > 0.5
    difference = float(np.hypot(*(np.subtract(bus_t["hand"], master_t["hand"]))))
    assert difference < 0.01, (bus_t, master_t)
    if exact:  # the object's first period is known exactly: lockstep gives the very same reach
        for key in ("hand", "hand_target_m", "gaze_on_table"):
            assert master_t[key] == bus_t[key], key


def test_the_object_appeared_after_the_warm_up(bus_reach):
    _, first_ns, _ = bus_reach
    assert first_ns >= WARMUP * 10_000_000
