"""Cost of hosting the brain as an FMU: the FMI 2.0 unit's do_step against the same brain step in-process.

The unit is built into a temporary folder and hosted by fmpy in this process. Both sides get the same observation (a
64x48 retina with one red object, look mode) and do the same work per call: one Euler step of every field. The FMU's
step adds the FMI call chain (ctypes -> pythonfmu's C++ -> Python), the retina decoding and the output copies.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time

import numpy as np

from benchmarks.timing import Figure
from brain.controller import Brain, BrainConfig
from fmu.variables import retina_of
from lookreach.interfaces import Observation


def _image(shape: tuple[int, int, int]) -> np.ndarray:
    image = np.full(shape, 128, np.uint8)
    rows, cols, _ = shape
    image[rows // 3 : rows // 3 + 6, 2 * cols // 3 : 2 * cols // 3 + 6] = (255, 38, 25)
    return image


def run(quick: bool = False) -> dict[str, Figure]:
    # One BLAS thread, as the brain intends (lookreach.runtime.limit_threads). Applied here again because that
    # helper acts once, on the libraries loaded at the time: called at CLI start it leaves the OpenBLAS copies of
    # scipy and opencv (loaded later) at their default threads, and both sides of this figure ~10x slower on a busy
    # two-core machine.
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _run(quick)


def _run(quick: bool) -> dict[str, Figure]:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from fmu.build import build
    from fmu.master import BulkReals

    n = 200 if quick else 2000
    retina = retina_of(BrainConfig())
    image = _image(retina.shape)
    intrinsics = retina.intrinsics(math.pi / 3)
    head_q, arm_q, hand = np.array([0.0, 0.9]), np.zeros(7), np.array([0.55, -0.4, 0.1])

    tmp = tempfile.mkdtemp(prefix="lookreach_bench_fmu_")
    try:
        path = build(tmp, fmi=2).path
        md = read_model_description(str(path))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(path), unzipdir=f"{tmp}/unit"),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="bench",
        )
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setInteger([vr["mode"]], [1])
        slave.exitInitializationMode()
        names = (
            [f"head_q[{i}]" for i in (1, 2)]
            + [f"arm_q[{i}]" for i in range(1, 8)]
            + [f"hand_pos[{i}]" for i in (1, 2, 3)]
            + [f"retina[{r + 1},{c + 1},{k + 1}]" for r, c, k in np.ndindex(*retina.shape)]
        )
        inputs = BulkReals(slave, [vr[x] for x in names])
        values = np.concatenate([head_q, arm_q, hand, image.ravel() / 255.0])
        outputs = BulkReals(slave, [vr["head_velocity[1]"], vr["head_velocity[2]"]])

        brain = Brain(BrainConfig(dt=0.01, seed=0))
        brain.set_mode("look")
        obs = Observation(time=0.0, image=image, intrinsics=intrinsics, head_q=head_q, arm_q=arm_q, hand_pos=hand)

        clock = time.perf_counter_ns
        t_fmu, t_set, t_period, t_brain = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        warmup = 20
        t = 0.0
        # Interleaved, so that both sides see the same machine load and the same phases of the looking cycle.
        for i in range(-warmup, n):
            a = clock()
            inputs.set(values)
            b = clock()
            slave.doStep(t, 0.01)
            c = clock()
            outputs.get()
            t += 0.01
            d = clock()
            brain.step(obs)
            e = clock()
            if i >= 0:
                t_set[i], t_fmu[i], t_period[i], t_brain[i] = b - a, c - b, d - a, e - d
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    ms = 1e-6
    brain_ms = float(np.median(t_brain)) * ms
    ratio = t_fmu / np.median(t_brain)
    return {
        # A ratio, not a time: FMU do_step / in-process Brain.step for the same work (unit "ratio"). Its baseline is
        # the in-process step itself, i.e. ratio 1.0, so speedup_vs_baseline reads as "fraction of in-process speed".
        "fmu.step_overhead": Figure(
            median=float(np.median(ratio)),
            unit="ratio",
            n=n,
            p99=float(np.percentile(ratio, 99)),
            target=1.3,
            baseline="brain.step in-process",
            baseline_median=1.0,
        ),
        "fmu.do_step": Figure(
            median=float(np.median(t_fmu)) * ms,
            unit="ms",
            n=n,
            p99=float(np.percentile(t_fmu, 99)) * ms,
            baseline="brain.step in-process",
            baseline_median=brain_ms,
        ),
        # Setting the 9228 Real inputs (retina included) with one fmi2SetReal from a numpy buffer: what a host adds
        # per control period on top of do_step.
        "fmu.set_inputs": Figure(
            median=float(np.median(t_set)) * ms, unit="ms", n=n, p99=float(np.percentile(t_set, 99)) * ms
        ),
        # A whole control period as a host sees it: set the inputs, do_step, get the command.
        "fmu.host_period": Figure(
            median=float(np.median(t_period)) * ms,
            unit="ms",
            n=n,
            p99=float(np.percentile(t_period, 99)) * ms,
            baseline="brain.step in-process",
            baseline_median=brain_ms,
        ),
    }
