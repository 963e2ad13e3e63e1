"""The retina: camera image -> colour strength over (x, y, hue bins)."""

import cv2
import numpy as np
import pytest

from brain.perception import Retina, RetinaParams, hue_bin, hue_of_rgb


def test_a_saturated_square_lands_in_its_cells_and_hue_bins_and_grey_gives_nothing():
    img = np.full((240, 320, 3), 128, np.uint8)
    cv2.rectangle(img, (200, 40), (239, 79), (30, 60, 220), -1)  # blue, covering cells x 40..47, y 8..15
    out = Retina(RetinaParams())(img)
    assert out.shape == (64, 48, 16)
    xs, ys, _ = np.nonzero(out)
    assert xs.min() >= 39 and xs.max() <= 48 and ys.min() >= 7 and ys.max() <= 16
    b = hue_bin(hue_of_rgb((30, 60, 220)), 16)
    inside = out[42, 11]
    assert np.argmax(inside) in (int(np.floor(b)), int(np.ceil(b)) % 16)
    sat = 1.0 - 30 / 220  # HSV saturation of the square
    assert inside.sum() == pytest.approx(sat, abs=0.01)
    assert out[5, 5].sum() == 0.0


def test_bad_image_is_rejected():
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        Retina()(np.zeros((240, 320), np.uint8))


def test_each_image_replaces_the_last_one_everywhere():
    """The retina clears only what the last image wrote: an object that moves or goes leaves nothing behind."""
    retina = Retina(RetinaParams())
    grey = np.full((240, 320, 3), 128, np.uint8)
    first = grey.copy()
    cv2.rectangle(first, (20, 20), (59, 59), (220, 40, 40), -1)
    cv2.rectangle(first, (200, 150), (239, 189), (40, 200, 60), -1)
    moved = grey.copy()
    cv2.rectangle(moved, (100, 100), (139, 139), (220, 40, 40), -1)
    a = retina(first).copy()
    b = retina(moved).copy()
    assert a[6, 6].sum() > 0.5 and a[43, 33].sum() > 0.5
    assert b[6, 6].sum() == 0.0 and b[43, 33].sum() == 0.0 and b[23, 23].sum() > 0.5
    np.testing.assert_array_equal(b, Retina(RetinaParams())(moved))  # as a fresh retina sees it
    assert not retina(grey).any()


def test_the_hue_shares_split_each_coloured_cell_between_its_two_bins_by_its_hue():
    """``Retina.share``: per coloured cell, the weights of its two nearest hue bins (summing to one, the larger one
    in the bin nearer its hue), without the strength; the colour strength is the same split times saturation; grey
    cells and cells an earlier image coloured hold nothing."""
    retina = Retina(RetinaParams())
    img = np.full((240, 320, 3), 128, np.uint8)
    rgb = (240, 130, 20)  # orange: a third of the way from bin 1 to bin 2
    cv2.rectangle(img, (200, 40), (239, 79), rgb, -1)
    out = retina(img).copy()
    share = retina.share
    b = hue_bin(hue_of_rgb(rgb), 16)
    lo = int(np.floor(b))
    assert share[42, 11].sum() == pytest.approx(1.0)
    assert share[42, 11, lo] == pytest.approx(1.0 - (b - lo), abs=0.02)
    assert share[42, 11, lo + 1] == pytest.approx(b - lo, abs=0.02)
    np.testing.assert_allclose(out[42, 11], share[42, 11] * out[42, 11].sum())
    assert share[5, 5].sum() == 0.0
    retina(np.full((240, 320, 3), 128, np.uint8))
    assert not retina.share.any()
