"""Checks that an experiment's target colour is one the brain can see and tell apart (before any run starts).

The retina (brain.perception) gives a pixel colour strength only above ``RetinaParams.min_saturation``, and codes its
hue in ``hue_bins`` bins: a target of a grey, white or black is invisible (every saccade cycle would time out), and
a distractor within one hue bin of the target is the same colour to the brain (a saccade to it is no error of the
target's gain map).
"""

from __future__ import annotations

import colorsys

from brain.perception import RetinaParams


def hue_and_saturation(rgb: tuple[int, int, int]) -> tuple[float, float]:
    """Hue [deg] and saturation [0, 1] of an RGB colour (0..255)."""
    h, s, _ = colorsys.rgb_to_hsv(*(c / 255.0 for c in rgb))
    return 360.0 * h, s


def check_visible(name: str, rgb: tuple[int, int, int], retina: RetinaParams = RetinaParams()) -> None:
    """ValueError if the colour has no colour strength for the retina."""
    _, sat = hue_and_saturation(rgb)
    if sat < retina.min_saturation:
        raise ValueError(
            f"{name} {list(rgb)} has saturation {sat:.2f}, below the retina's {retina.min_saturation}: the brain "
            "cannot see it (grey, white and black have no colour strength)"
        )


def check_distinct(
    rgb: tuple[int, int, int], objects, retina: RetinaParams = RetinaParams(), of: str = "the target's colour"
) -> None:
    """ValueError naming the first visible object within one hue bin of ``rgb`` (``of`` names ``rgb``)."""
    hue, _ = hue_and_saturation(rgb)
    width = 360.0 / retina.hue_bins
    for obj in objects:
        h, s = hue_and_saturation(obj.colour)
        if s >= retina.min_saturation and abs((h - hue + 180.0) % 360.0 - 180.0) < width:
            raise ValueError(
                f"the scene's object {obj.name!r} {list(obj.colour)} is within one hue bin ({width:g} deg) of "
                f"{of} {list(rgb)}: the brain cannot tell them apart"
            )


def check_sequence_colours(objects, retina: RetinaParams = RetinaParams()) -> None:
    """A sequence tells objects apart by colour (brain.reaching.sequencing): ValueError if no object is visible or
    two visible objects are within one hue bin of each other."""
    visible = [o for o in objects if hue_and_saturation(o.colour)[1] >= retina.min_saturation]
    if not visible:
        raise ValueError("no object of the scene has a colour the brain can see (all grey, white or black)")
    for i, obj in enumerate(visible):
        check_distinct(obj.colour, visible[i + 1 :], retina, of=f"{obj.name!r}'s colour")
