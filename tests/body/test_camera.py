"""Rendering: objects land where the projection says, nearer things hide farther ones, the hand is the magenta one."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest

from body import Body, BodyConfig, Scene, SceneObject
from body.camera import Renderer, Solid, intrinsics_for


def hue_mask(img: np.ndarray, hue_deg: float, tol: float = 12.0, min_sat: float = 0.5) -> np.ndarray:
    """Pixels whose hue is within ``tol`` of ``hue_deg`` and whose saturation is at least ``min_sat``."""
    f = img.astype(float) / 255.0
    mx, mn = f.max(axis=2), f.min(axis=2)
    sat = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-12), 0.0)
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    d = np.maximum(mx - mn, 1e-12)
    h = np.where(mx == r, ((g - b) / d) % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60.0
    dist = np.abs((h - hue_deg + 180.0) % 360.0 - 180.0)
    return (dist < tol) & (sat >= min_sat)


def centroid(mask: np.ndarray) -> np.ndarray:
    v, u = np.nonzero(mask)
    return np.array([u.mean(), v.mean()])


def hue_of(rgb) -> float:
    return 360.0 * colorsys.rgb_to_hsv(*(c / 255 for c in rgb))[0]


@pytest.fixture(scope="module")
def lone_body():
    return Body(BodyConfig(), scene=Scene())


@pytest.mark.parametrize("xy", [(0.6, 0.0), (0.45, 0.25), (0.75, -0.2), (0.5, -0.1)])
def test_rendered_ball_centre_lands_on_its_projection(lone_body, xy):
    body = lone_body
    body.scene.clear()
    body.scene.add(SceneObject("ball", "blue", "sphere", 0.04, xy))
    centre = np.array([xy[0], xy[1], 0.02])
    # Expected pixel from the camera pose and K, computed here.
    T = body.kinematics.camera_pose(body.q)
    pc = T[:3, :3].T @ (centre - T[:3, 3])
    x = body.intrinsics.K @ pc
    expected = x[:2] / x[2]
    assert np.abs(body.kinematics.project(centre) - expected).max() < 0.5
    img = body.render_camera()
    mask = hue_mask(img, hue_of((30, 60, 220)))
    assert mask.sum() > 20
    assert np.abs(centroid(mask) - expected).max() < 1.0


def test_ball_on_a_stand_is_seen_at_its_raised_centre_and_the_stand_has_no_colour(lone_body):
    body = lone_body
    body.scene.clear()
    body.scene.add(SceneObject("ball", "blue", "sphere", 0.04, (0.6, 0.1), stand=0.12))
    img = body.render_camera()
    mask = hue_mask(img, hue_of((30, 60, 220)))
    raised = body.kinematics.project(np.array([0.6, 0.1, 0.14]))
    on_table = body.kinematics.project(np.array([0.6, 0.1, 0.02]))
    assert mask.sum() > 20 and np.abs(centroid(mask) - raised).max() < 1.0
    assert np.hypot(*(raised - on_table)) > 10.0  # the raise is visible, so the check above can fail
    # The stand is drawn under the ball (a column of pixels darker than the table) and has no colour.
    column = img[int(raised[1]) + 12 : int(on_table[1]) - 2, int(round(on_table[0]))].astype(float)
    assert len(column) > 5
    sat = (column.max(axis=1) - column.min(axis=1)) / np.maximum(column.max(axis=1), 1.0)
    assert sat.max() < 0.1
    table = img[int(on_table[1]) + 15, int(round(on_table[0]))].astype(float).mean()
    assert (column.mean(axis=1) < table - 20).sum() >= 3


def test_ball_is_about_as_big_as_the_pinhole_predicts(lone_body):
    body = lone_body
    body.scene.clear()
    body.scene.add(SceneObject("ball", "green", "sphere", 0.06, (0.6, 0.1)))
    centre = np.array([0.6, 0.1, 0.03])
    dist = np.linalg.norm(centre - body.kinematics.camera_pose(body.q)[:3, 3])
    area = hue_mask(body.render_camera(), hue_of((30, 170, 50))).sum()
    expected = np.pi * (body.intrinsics.fx * 0.03 / dist) ** 2
    assert abs(area / expected - 1.0) < 0.15


def test_nearer_object_hides_the_farther_one():
    intr = intrinsics_for(160, 120, 60.0)
    r = Renderer(intr)
    cam = np.eye(4)  # optical frame = world: z forward
    near = np.eye(4)
    near[:3, 3] = (0.0, 0.0, 1.0)
    far = np.eye(4)
    far[:3, 3] = (0.0, 0.0, 2.0)
    red, blue = (220, 30, 30), (30, 60, 220)
    for order in (
        [Solid("sphere", near, (0.1,), red), Solid("box", far, (0.5, 0.5, 0.5), blue)],
        [Solid("box", far, (0.5, 0.5, 0.5), blue), Solid("sphere", near, (0.1,), red)],
    ):
        img = r.render(cam, order)
        assert tuple(img[60, 80]) == red  # the centre pixel shows the near sphere, whatever the list order
        assert hue_mask(img, hue_of(blue)).sum() > 100  # the box shows around it


def test_hand_is_the_only_magenta_thing_and_sits_where_the_hand_is(body):
    body.reset()
    img = body.render_camera()
    mask = hue_mask(img, hue_of((230, 26, 217)), tol=15)
    assert mask.sum() > 50
    # All magenta pixels lie inside the projected bounding box of the hand's geometry (palm + fingers).
    kin = body.kinematics
    tcp = kin.frame_pose("hand_tcp")
    pts = [
        tcp[:3, :3] @ np.array([dx, dy, dz]) + tcp[:3, 3]
        for dx in (-0.05, 0.05)
        for dy in (-0.05, 0.05)
        for dz in (-0.17, 0.02)
    ]
    uv = kin.project(np.array(pts))
    v, u = np.nonzero(mask)
    assert u.min() >= uv[:, 0].min() - 1 and u.max() <= uv[:, 0].max() + 1
    assert v.min() >= uv[:, 1].min() - 1 and v.max() <= uv[:, 1].max() + 1


def test_table_is_low_saturation_and_fills_the_view(body):
    body.reset()
    img = body.render_camera()
    K = body.intrinsics
    centre_pixel = img[int(K.cy), int(K.cx)].astype(float)
    assert (centre_pixel.max() - centre_pixel.min()) / centre_pixel.max() < 0.15
    assert img.shape == (K.height, K.width, 3) and img.dtype == np.uint8


def test_solids_that_reach_behind_the_camera():
    """A box reaching behind the camera is clipped at the near plane and drawn (as the ray caster sees it); a
    cylinder or a sphere crossing the near plane is left out, as documented, and nothing else is disturbed."""
    from body.reference_render import raycast

    intr = intrinsics_for(160, 120, 60.0)
    r = Renderer(intr)
    cam = np.eye(4)  # optical frame = world: z forward, y down
    slab = np.eye(4)
    slab[:3, 3] = (0.0, 0.3, 0.5)  # a floor 0.25 m below the eye, from 0.5 m behind it to 1.5 m ahead
    ball, post, crossing = np.eye(4), np.eye(4), np.eye(4)
    ball[:3, 3] = (0.3, -0.1, 1.2)
    post[:3, 3] = (-0.3, -0.1, 1.2)
    crossing[:3, 3] = (0.0, -0.2, 0.0)
    green, red, blue, yellow = (40, 200, 60), (220, 30, 30), (30, 60, 220), (230, 200, 30)
    solids = [
        Solid("box", slab, (2.0, 0.1, 2.0), green),
        Solid("sphere", ball, (0.08,), red),
        Solid("cylinder", post, (0.06, 0.3), blue),
        Solid("cylinder", crossing, (0.05, 0.6), yellow),
        Solid("sphere", crossing, (0.1,), yellow),
    ]
    img = r.render(cam, solids)
    ref = raycast(intr, cam, solids[:3])
    for rgb in (green, red, blue):
        a, b = hue_mask(img, hue_of(rgb)), hue_mask(ref, hue_of(rgb))
        assert b.sum() > 50
        assert (a & b).sum() / (a | b).sum() > 0.9, rgb
    assert hue_mask(img, hue_of(yellow)).sum() == 0
    assert hue_mask(img, hue_of(green))[-1].all()  # the floor runs under the eye to the image's lower edge


@pytest.mark.parametrize("scene_name, head", [("three", (0.0, 0.9)), ("arc", (0.2, 0.8)), ("three", (-0.4, 1.0))])
def test_painter_matches_a_z_buffer_ray_caster(scene_name, head):
    """Same silhouettes and occlusions as the per-pixel reference renderer, colour by colour."""
    from body import load_scene
    from body.reference_render import raycast

    body = Body(BodyConfig(initial_head=head), scene=load_scene(scene_name))
    body.kinematics.update(body.q)
    pose = body.kinematics.camera_pose()
    solids = body.world.solids()
    fast = body.renderer.render(pose, solids)
    ref = raycast(body.intrinsics, pose, solids)
    colours = {o.colour for o in body.scene.objects} | {(230, 26, 217)}
    checked = 0
    for rgb in colours:
        a, b = hue_mask(fast, hue_of(rgb), tol=8), hue_mask(ref, hue_of(rgb), tol=8)
        if b.sum() < 10:
            continue
        iou = (a & b).sum() / (a | b).sum()
        assert iou > 0.85, (rgb, iou)
        checked += 1
    assert checked >= 3
