"""Body figures: one control period without an image, and one camera frame, each against a naive way measured in the
same run.

- ``body.step``: ``Body.step`` (head clamp + velocity IK + Exudyn servos over 10 ms, no image; target 0.5 ms) against
  the same step with ``mbs.SolveDynamic(..., updateInitialValues=True)`` per integration chunk (a new solver set up on
  every call, the way the Exudyn examples step in chunks).
- ``body.camera.render``: the painter's-algorithm renderer for a 320 x 240 frame of the "three" scene (target 2 ms)
  against a per-pixel numpy ray caster with a z-buffer over the same solids (all rays at once, one solid at a time).
"""

from __future__ import annotations

import math

from benchmarks.timing import Figure, figure_ms


def run(quick: bool) -> dict[str, Figure]:
    from body import Body, BodyConfig, load_scene
    from body.reference_render import raycast
    from lookreach.interfaces import Command

    n = 200 if quick else 2000
    figures: dict[str, Figure] = {}

    def stepper(body: Body):
        k = [0]

        def step():
            # A slow circle over the workspace: the IK, the limits and the servos all work every period.
            k[0] += 1
            a = 0.01 * k[0]
            body.step(
                Command([0.3 * math.sin(a), 0.2 * math.cos(a)], [0.1 * math.cos(a), 0.1 * math.sin(a), 0.0]),
                render=False,
            )

        return step

    fast = Body(BodyConfig(render=False), scene=load_scene("three"))
    naive = Body(BodyConfig(render=False), scene=load_scene("three"))
    naive.multibody.step = naive.multibody.step_reference
    figures["body.step"] = figure_ms(
        stepper(fast), n, target=0.5, baseline=("mbs.SolveDynamic per chunk", stepper(naive), max(50, n // 10))
    )

    body = Body(BodyConfig(), scene=load_scene("three"))
    kin = body.kinematics
    kin.update(body.q)
    pose = kin.camera_pose()
    solids = body.world.solids()
    figures["body.camera.render"] = figure_ms(
        lambda: body.renderer.render(pose, solids),
        n,
        target=2.0,
        baseline=("per-pixel numpy ray cast", lambda: raycast(body.intrinsics, pose, solids), 10 if quick else 30),
    )
    return figures
