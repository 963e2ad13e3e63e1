"""The bus half of tests/fmu/test_reach.py, in its own process (the test process hosts FMUs, and keeping zenoh out of
it keeps the two libraries' exit-time clean-ups apart):

    python tests/fmu/bus_reach.py MAPS.npz OUT.json

``lookreach body`` and ``lookreach brain`` run as two processes in lockstep on 127.0.0.1 (``experiments.rig.BusRig``);
the brain starts in mode reach with the maps and the colour cue, runs WARMUP periods on the empty table, and
``experiments.reach.run_reach`` then adds the object and waits for the reach. A subscriber on the camera images finds
the first image that shows the object. OUT.json: {"report": run_reach's report, "first_ns": that image's stamp,
"exact": whether the image of the period before was seen without the object}.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path

import numpy as np

from body.scene import NAMED_COLOURS
from brain.perception import hue_of_rgb
from experiments.reach import ReachConfig, run_reach
from experiments.rig import BusRig

TARGET = (0.6, 0.05)
COLOUR = "red"
SEED = 0
WARMUP = 50  # periods over the bus before the object is added
DT_NS = 10_000_000  # the body's control period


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


def main(maps: str, out: str) -> int:
    # Terminated by the test (a timeout): leave through the with-block, so that the rig stops body and brain.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
    hue = hue_of_rgb(NAMED_COLOURS[COLOUR])
    with BusRig(seed=SEED, brain_options={"maps": maps, "mode": "reach", "cue_hue": hue}) as rig:
        sight = FirstSight(rig)
        try:
            # Let the brain run in mode reach on the empty table for a while first, so that the object appears at
            # a period well into the run (the master has to reproduce that schedule).
            for _ in range(WARMUP):  # the rig lets the body run only as far as the experiment reads
                rig.step()
            report = run_reach(rig, ReachConfig(targets=(TARGET,), colour=COLOUR))
            first, exact = sight.first(DT_NS)
        finally:
            sight.close()
    import brain

    Path(out).write_text(
        json.dumps({"report": report, "first_ns": first, "exact": exact, "brain_from": brain.__file__})
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
