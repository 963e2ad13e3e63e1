"""The DNF brain's factory options (``lookreach brain --option KEY=VALUE``, the bus's controller registry) are checked
when the brain is built: a bad one is a ValueError that names it, and ``lookreach brain`` refuses it before it runs."""

from __future__ import annotations

import math

import pytest

from brain.controller import make_brain
from lookreach.cli import main


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        ({"goals": [[math.nan, 0.1]]}, r"goals\[0\]: expected two finite numbers"),
        ({"goals": [[0.6, 0.1], [5, 5]]}, r"goals\[1\]: \(5, 5\) m lies outside the hand field"),
        ({"goals": "x"}, "goals: expected a list of"),
        ({"goals": []}, "goals: no goals"),
        ({"obstacles": [["0.6", 0.1, 0.03]]}, r"obstacle 0: expected \[x, y\] or \[x, y, radius\]"),
        ({"obstacles": 5}, "obstacles: expected a list"),
        ({"grid": "0.1"}, "learn_grid must be a number"),
        ({"seed": "x"}, "seed must be an integer"),
        ({"seed": -5}, "seed must be an integer"),
        ({"mode": "reach", "cue_hue": 400}, "cue_hue must be a hue in 0..360"),
        ({"maps": 5}, "maps: expected a file path"),
    ],
)
def test_bad_options_are_refused_with_their_name(options, expected):
    with pytest.raises(ValueError, match=expected):
        make_brain(**options)


def test_good_options_are_taken():
    brain = make_brain(goals=[[0.5, 0.0], [0.6, 0.1]], obstacles=[[0.6, 0.0, 0.03]], seed=3, mode="reach", cue_hue=0)
    assert brain.reaching.goals == [(0.5, 0.0), (0.6, 0.1)]
    assert brain.obstacles == [(0.6, 0.0, 0.03)]


def test_the_brain_command_refuses_a_bad_option_before_it_runs(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["brain", "--option", "goals=[[NaN, 0.1]]", "--duration", "1"])
    assert exc.value.code == 2
    assert "cannot build controller 'dnf': goals[0]: expected two finite numbers" in capsys.readouterr().err
