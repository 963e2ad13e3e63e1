"""``lookreach bench --json --only bus`` runs and reports both bus figures with their same-run baselines, and the
raw round-trip floor under them."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ENTRY, ROOT, env


def test_bus_bench_quick_reports_both_figures():
    out = subprocess.run(
        [sys.executable, *ENTRY, "bench", "--json", "--only", "bus", "--quick"],
        capture_output=True,
        text=True,
        env=env(),
        cwd=ROOT,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    figures = json.loads(out.stdout)["figures"]
    floors = {name: figures.pop(name) for name in ("bus.roundtrip", "bus.roundtrip.image")}
    assert set(figures) == {"bus.image.latency", "bus.lockstep.period"}
    for name, fig in floors.items():
        assert fig["unit"] == "ms" and fig["n"] >= 200 and 0 < fig["median"] <= fig["p99"], name
    # a lockstep period holds one round trip with an image in it (medians of separate runs: with some slack)
    assert figures["bus.lockstep.period"]["median"] > 0.5 * floors["bus.roundtrip.image"]["median"]
    for name, fig in figures.items():
        assert fig["unit"] == "ms" and fig["n"] >= 200, name
        assert 0 < fig["median"] <= fig["p99"], name
        assert fig["baseline"]["median"] > 0 and fig["target"] > 0, name
    # the transport is not free: the bus figure is above its no-bus baseline
    assert figures["bus.lockstep.period"]["median"] > figures["bus.lockstep.period"]["baseline"]["median"]
