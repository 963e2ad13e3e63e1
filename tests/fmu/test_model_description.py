"""Both units validate with zero problems, and their model descriptions say what the FMU README promises."""

from __future__ import annotations

import math
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from brain.controller import Brain, BrainConfig
from brain.looking import LookingParams
from brain.reaching import GRID_SPACING_RANGE
from fmu.variables import MODES

RETINA = BrainConfig().looking.retina


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_validation_reports_no_problem(units, fmi):
    assert validate_fmu(str(units[fmi])) == []


@pytest.fixture(scope="module")
def md2(fmu2):
    return read_model_description(str(fmu2))


@pytest.fixture(scope="module")
def md3(fmu3):
    return read_model_description(str(fmu3))


def _by_name(md):
    return {v.name: v for v in md.modelVariables}


def test_fmi2_key_variables(md2):
    v = _by_name(md2)
    assert md2.fmiVersion == "2.0" and md2.coSimulation.modelIdentifier == "LookReachBrain"
    cs = md2.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize
    # inputs
    for name, unit in (("head_q[1]", "rad"), ("head_q[2]", "rad"), ("hand_pos[3]", "m"), ("arm_q[7]", "rad")):
        assert (v[name].causality, v[name].variability, v[name].type, v[name].unit) == (
            "input",
            "continuous",
            "Real",
            unit,
        ), name
    mode = v["mode"]
    assert (mode.causality, mode.type, int(mode.min), int(mode.max)) == ("input", "Integer", 0, len(MODES) - 1)
    assert all(f"{i} = {m}" in mode.description for i, m in enumerate(MODES))
    # every task of the brain, and the integers of the looking modes as they always were
    assert set(MODES) == set(Brain.modes) and MODES[:4] == ("idle", "look", "learn", "reach")
    # the brain's event counters are Integer outputs (a master waits for a reach with them)
    assert v["counters.org.reaches"].type == "Integer" and v["counters.org.reaches"].causality == "output"
    assert (v["learn_grid"].causality, v["learn_grid"].unit, float(v["learn_grid"].start)) == (
        "parameter",
        "m",
        BrainConfig().learn_grid,
    )
    # a host is told the spacings the brain takes (it refuses others when the unit is initialised)
    assert (float(v["learn_grid"].min), float(v["learn_grid"].max)) == GRID_SPACING_RANGE
    retina = [n for n in v if n.startswith("retina[")]
    assert len(retina) == RETINA.height * RETINA.width * 3
    assert f"retina[{RETINA.height},{RETINA.width},3]" in v
    assert all(v[n].causality == "input" and float(v[n].max) == 1.0 for n in retina[:10])
    # outputs: exact start values, units
    for name, unit in (("head_velocity[1]", "rad/s"), ("head_velocity[2]", "rad/s"), ("hand_velocity[1]", "m/s")):
        o = v[name]
        assert (o.causality, o.variability, o.initial, o.unit, float(o.start)) == (
            "output",
            "discrete",
            "exact",
            unit,
            0.0,
        ), name
    nodes = [n for n in v if n.startswith("nodes.")]
    assert "nodes.look.select" in nodes and "nodes.look.eof" in nodes
    assert all(v[n].causality == "output" and v[n].initial == "exact" for n in nodes)
    assert v["peaks.look.motor_memory_rad[1]"].unit == "rad"
    assert v["peak_valid.look.motor_memory_rad"].type == "Boolean"
    assert v["steps"].type == "Integer"
    # parameters
    assert (v["dt"].causality, v["dt"].variability, v["dt"].unit) == ("parameter", "fixed", "s")
    assert float(v["dt"].start) == BrainConfig().dt
    assert (v["seed"].type, v["seed"].causality) == ("Integer", "parameter")
    assert (v["cue_hue"].variability, v["cue_hue"].unit, v["use_cue"].type) == ("tunable", "deg", "Boolean")
    assert v["maps_path"].type == "String" and v["maps_path"].variability == "fixed"
    assert float(v["looking.tau_adapt"].start) == LookingParams().tau_adapt
    assert math.isclose(float(v["camera_hfov"].start), math.pi / 3)
    # every variable is described, every Real with a unit has it defined
    assert all(x.description for x in md2.modelVariables)
    defined = {u.name: u for u in md2.unitDefinitions}
    assert {x.unit for x in md2.modelVariables if x.unit} <= set(defined)
    assert math.isclose(defined["deg"].baseUnit.factor, math.pi / 180) and defined["rad/s"].baseUnit.s == -1
    # value references are unique
    assert len({x.valueReference for x in md2.modelVariables}) == len(md2.modelVariables)


def test_fmi3_arrays_and_units(md3):
    v = _by_name(md3)
    assert md3.fmiVersion == "3.0"
    retina = v["retina"]
    assert retina.type == "Float64" and [int(d.start) for d in retina.dimensions] == [RETINA.height, RETINA.width, 3]
    assert len(str(retina.start).split()) in (1, RETINA.height * RETINA.width * 3)
    assert [int(d.start) for d in v["head_velocity"].dimensions] == [2]
    assert (v["head_velocity"].causality, v["head_velocity"].initial, v["head_velocity"].unit) == (
        "output",
        "exact",
        "rad/s",
    )
    assert [int(d.start) for d in v["hand_pos"].dimensions] == [3] and v["hand_pos"].unit == "m"
    assert v["mode"].type == "Int32" and v["time"].causality == "independent"
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canHandleVariableCommunicationStepSize
    assert {x.unit for x in md3.modelVariables if getattr(x, "unit", None)} <= {u.name for u in md3.unitDefinitions}


def test_units_carry_the_project_packages(units):
    for path in units.values():
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
        for module in (
            "brain/controller.py",
            "brain/dnf/simulator.py",
            "lookreach/interfaces.py",
            "fmu/brain_unit.py",
            "fmu/variables.py",
        ):
            assert f"resources/{module}" in names, (path.name, module)
        assert not any("__pycache__" in n for n in names)
