"""Checks that an experiment's target colour is one the brain can see and tell apart (before any run starts).

The retina (brain.perception) gives a pixel colour strength only where saturation and value reach
``RetinaParams.min_saturation`` and ``min_value``, and codes its hue in ``hue_bins`` bins: a grey, white, black or
very dark target is invisible (every saccade cycle would time out), and a distractor closer in hue than one bin's
width is the same colour to the brain (a saccade to it is no error of the target's gain map).
"""

from __future__ import annotations

from body.scene import hsv, hue_distance
from brain.perception import RetinaParams


def visible(rgb: tuple[int, int, int], retina: RetinaParams = RetinaParams()) -> bool:
    """Whether the retina gives the colour any colour strength."""
    _, sat, val = hsv(rgb)
    return sat >= retina.min_saturation and val >= retina.min_value


def check_visible(name: str, rgb: tuple[int, int, int], retina: RetinaParams = RetinaParams()) -> None:
    """ValueError if the colour has no colour strength for the retina."""
    if not visible(rgb, retina):
        _, sat, val = hsv(rgb)
        raise ValueError(
            f"{name} {list(rgb)} (saturation {sat:.2f}, value {val:.2f}; the retina needs {retina.min_saturation} "
            f"and {retina.min_value}): the brain cannot see it (grey, white and black have no colour strength)"
        )


def check_distinct(
    rgb: tuple[int, int, int], objects, retina: RetinaParams = RetinaParams(), of: str = "the target's colour"
) -> None:
    """ValueError naming the first visible object closer in hue to ``rgb`` than one hue bin (``of`` names
    ``rgb``)."""
    hue = hsv(rgb)[0]
    width = 360.0 / retina.hue_bins
    for obj in objects:
        if visible(obj.colour, retina) and hue_distance(hsv(obj.colour)[0], hue) < width:
            raise ValueError(
                f"the scene's object {obj.name!r} {list(obj.colour)} is closer in hue than one hue bin ({width:g} "
                f"deg) to {of} {list(rgb)}: the brain cannot tell them apart"
            )


def check_sequence_colours(objects, retina: RetinaParams = RetinaParams()) -> None:
    """A sequence tells objects apart by colour (brain.reaching.sequencing): ValueError if no object is visible or
    two visible objects are closer in hue than one hue bin."""
    if not objects:
        raise ValueError("the scene has no objects: a sequence needs at least one to reach for")
    seen = [o for o in objects if visible(o.colour, retina)]
    if not seen:
        raise ValueError("no object of the scene has a colour the brain can see (all grey, white, black or dark)")
    for i, obj in enumerate(seen):
        try:
            check_distinct(obj.colour, seen[i + 1 :], retina, of=f"{obj.name!r}'s colour")
        except ValueError as err:
            raise ValueError(f"{err} (a sequence tells its objects apart by colour)") from None
