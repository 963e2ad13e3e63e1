"""Scene objects may touch but not intersect: the geometry of body.overlap and the refusals of a scene."""

from __future__ import annotations

import json
import math

import pytest

from body import Scene, SceneObject
from body.overlap import OVERLAP_TOLERANCE, overlap
from body.scene import SceneError, scene_from_dict


def ball(name, x, y, d=0.05, stand=0.0):
    return SceneObject(name, "red", "sphere", d, (x, y), stand=stand)


def can(name, x, y, d=0.06, h=0.10):
    return SceneObject(name, "blue", "cylinder", (d, h), (x, y))


def brick(name, x, y, size=(0.10, 0.04, 0.05), yaw=0.0, stand=0.0):
    return SceneObject(name, "yellow", "box", size, (x, y), yaw=yaw, stand=stand)


@pytest.mark.parametrize(
    "a, b, expected",
    [
        (ball("a", 0.6, 0.0), ball("b", 0.64, 0.0), 0.01),  # centres 4 cm apart, radii 2.5 cm
        # overhanging on its post: the balls are 2.2 cm apart, the post decides (0.9 cm clear of the low ball)
        (ball("a", 0.6, 0.0), ball("b", 0.6, 0.04, stand=0.06), -0.009),
        (can("a", 0.6, 0.0), can("b", 0.65, 0.0), 0.01),
        (brick("a", 0.6, 0.0), brick("b", 0.6, 0.05), -0.01),  # side by side, 1 cm apart along y
        (brick("a", 0.6, 0.0), brick("b", 0.6, 0.03), 0.01),
        (brick("a", 0.6, 0.0), can("b", 0.6 + 0.05 + 0.03, 0.0), 0.0),  # the can touches the brick's end
        (ball("a", 0.6, 0.0), brick("b", 0.6, 0.035, stand=0.06), -0.004),  # above the ball's side, its post beside
        (ball("a", 0.6, 0.0), ball("b", 0.6, 0.0), 0.05),  # in one place
    ],
)
def test_how_far_two_objects_reach_into_each_other(a, b, expected):
    assert overlap(a, b) == pytest.approx(expected, abs=1e-9)
    assert overlap(b, a) == pytest.approx(expected, abs=1e-9)


def test_a_turned_box_is_tested_by_its_own_outline_not_its_circumscribed_circle():
    long = brick("a", 0.6, 0.0, size=(0.20, 0.02, 0.05))
    # 9 cm from the centre across the brick: inside its circumscribed circle (10 cm), 8 cm clear of its side
    assert overlap(long, can("b", 0.6, 0.09, d=0.02)) == pytest.approx(-0.07, abs=1e-9)
    turned = brick("a", 0.6, 0.0, size=(0.20, 0.02, 0.05), yaw=90)
    assert overlap(turned, can("b", 0.6, 0.09, d=0.02)) > 0.005
    diamond = brick("c", 0.6, 0.0, size=(0.10, 0.10, 0.05), yaw=45)  # a corner points along +x, 7.07 cm out
    assert overlap(diamond, brick("d", 0.6 + 0.05 * math.sqrt(2) + 0.05 + 0.002, 0.0)) == pytest.approx(-0.002)
    # 2 mm past the corner: 2 mm in (unturned, the same square would be 1.9 cm clear of it)
    assert overlap(diamond, brick("d", 0.6 + 0.05 * math.sqrt(2) + 0.05 - 0.002, 0.0)) == pytest.approx(0.002)


def test_a_post_is_a_solid_too():
    high = ball("a", 0.6, 0.0, stand=0.20)
    low = brick("b", 0.6, 0.0, size=(0.10, 0.10, 0.05))  # the ball's post would pierce it
    assert overlap(high, low) > 0.005
    assert overlap(high, brick("c", 0.6, 0.06 + 0.006, size=(0.10, 0.10, 0.05))) < OVERLAP_TOLERANCE


def test_a_scene_refuses_an_intersecting_object_and_keeps_what_it_had():
    scene = Scene.of([ball("a", 0.6, 0.0), ball("b", 0.6, 0.05)])  # touching
    with pytest.raises(SceneError, match=r"position: 'c' at \(0\.620, 0\.000\) would reach 3\.0 cm into 'a'"):
        scene.add(ball("c", 0.62, 0.0))
    with pytest.raises(SceneError, match="into 'a'"):
        scene.move("b", 0.6, 0.02)
    assert [o.position for o in scene.objects] == [(0.6, 0.0), (0.6, 0.05)]
    assert scene.version == 2  # neither refused edit counted
    scene.move("b", 0.6, 0.10)  # moving clear is fine, and an object never collides with itself
    scene.move("b", 0.6, 0.11)


def test_a_scene_file_with_intersecting_objects_names_them():
    doc = {"objects": [ball("a", 0.6, 0.0).to_dict(), can("b", 0.8, 0.1).to_dict(), ball("c", 0.79, 0.1).to_dict()]}
    with pytest.raises(SceneError, match=r"^objects\[2\]\.position: 'c' .* into 'b'"):
        scene_from_dict(json.loads(json.dumps(doc)))


def test_the_shipped_scenes_hold_no_intersecting_objects():
    from body import load_scene
    from body.scene import shipped_scenes

    for name in shipped_scenes():
        objects = load_scene(name).objects
        for i, a in enumerate(objects):
            for b in objects[i + 1 :]:
                assert overlap(a, b) <= OVERLAP_TOLERANCE, (name, a.name, b.name)
