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


def check_distinct(rgb: tuple[int, int, int], objects, retina: RetinaParams = RetinaParams()) -> None:
    """ValueError naming the first visible object within one hue bin of ``rgb``."""
    hue, _ = hue_and_saturation(rgb)
    width = 360.0 / retina.hue_bins
    for obj in objects:
        h, s = hue_and_saturation(obj.colour)
        if s >= retina.min_saturation and abs((h - hue + 180.0) % 360.0 - 180.0) < width:
            raise ValueError(
                f"the scene's object {obj.name!r} {list(obj.colour)} is within one hue bin ({width:g} deg) of the "
                f"target's colour {list(rgb)}: the brain cannot tell them apart"
            )
