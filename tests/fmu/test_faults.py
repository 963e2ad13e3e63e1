"""Bad input in each host, each in its own process: every bad call is logged with status Error, nothing bad is
stored, the next step fails unless the host corrected the value first, and the host process and the instance go on.

What the host sees (fmu/README.md, "Bad input"): fmpy FMI 2.0 fmi2Error from the bad call and from the step after it
(the unit's front library, fmu/status_shim.c), fmpy FMI 3.0 fmi3OK from the call and fmi3Error from the step,
libcosim a failed ``execution.step()`` (after which it steps that execution no more; the unit built with
``--bad-input discard`` gives libcosim pythonfmu's statuses, and its steps resume once the value is corrected);
ecos ignores the step status, so there the unit's ``steps`` output shows that it did not step.
"""

from __future__ import annotations

import math

import pytest

from fmu.brain_unit import BrainUnit, UnitError

from .conftest import finish_host, start_host

ERROR2 = "fmi2DoStep failed with status 3 (error)"
ERROR3 = "fmi3DoStep failed with status 3 (error)"


def _run(host: str, unit, tmp_path_factory):
    out = tmp_path_factory.mktemp(host) / "record.json"
    record, stdout = finish_host(start_host(host, unit, out), out)  # asserts exit status 0: the host survived
    return dict(record["calls"]), record, stdout.splitlines()


@pytest.fixture(scope="module")
def faults(fmu2, tmp_path_factory):
    return _run("faults", fmu2, tmp_path_factory)


@pytest.fixture(scope="module")
def faults3(fmu3, tmp_path_factory):
    return _run("faults3", fmu3, tmp_path_factory)


@pytest.fixture(scope="module")
def faults_libcosim(fmu2_discard, tmp_path_factory):
    # libcosim aborts the process (std::terminate) when fmi2Set* returns fmi2Error while it initialises: hosts like it
    # use the unit built with --bad-input discard.
    return _run("faults-libcosim", fmu2_discard, tmp_path_factory)


@pytest.fixture(scope="module")
def faults_libcosim_error(fmu2, tmp_path_factory):
    return _run("faults-libcosim-error", fmu2, tmp_path_factory)


@pytest.fixture(scope="module")
def faults_ecos(fmu2, tmp_path_factory):
    return _run("faults-ecos", fmu2, tmp_path_factory)


# -- fmpy, FMI 2.0 ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, message",
    [
        ("set dt=-1", "dt = -1.0 rejected: must be within [0.0001, inf]; it keeps its previous value 0.01"),
        ("set dt=nan", "dt = nan rejected: not a finite number"),
        ("exit init with missing maps", "maps_path: /nonexistent/maps.npz: no such maps file"),
        ("set head_q[1]=nan", "head_q[1] = nan rejected: not a finite number; it keeps its previous value"),
        ("set retina[1,1,1]=inf", "retina[1,1,1] = inf rejected: not a finite number"),
        ("set mode=99", "mode = 99 rejected: allowed 0..3"),
        ("set hand_pos[1]=1e300", "hand_pos[1] = 1e+300 rejected: must be within [-100.0, 100.0]"),
        ("set output head_velocity[1]", "head_velocity is an output variable and cannot be set"),
        ("set fixed parameter dt after init", "dt is a fixed parameter"),
    ],
)
def test_bad_call_is_logged_as_an_error(faults, call, message):
    calls, _, lines = faults
    assert call in calls
    # fmpy's logger prints the unit's messages as "[ERROR] ..."
    assert any(line.startswith("[ERROR]") and message in line for line in lines), "\n".join(lines[-40:])


@pytest.mark.parametrize(
    "call",
    [
        "set head_q[1]=nan",
        "set retina[1,1,1]=inf",
        "set mode=99",
        "set output head_velocity[1]",
        "set fixed parameter dt after init",
        "set head_q[1]=nan, head_q[2]=0.5 in one call",
        "set hand_pos[1]=1e300",
    ],
)
def test_the_step_after_a_bad_call_fails_and_the_next_one_runs(faults, call):
    calls, _, lines = faults
    setter = "fmi2SetInteger" if "mode" in call else "fmi2SetReal"
    assert calls[call] == f"FMICallException: {setter} failed with status 3 (error)."
    assert ERROR2 in calls[f"step after {call}"]
    assert any(line.startswith("[ERROR] step from t =") and "earlier call was rejected" in line for line in lines)


def test_a_bad_value_corrected_before_the_step_does_not_fail_it(faults):
    calls, _, lines = faults
    # the bad call itself is an error; the valid value set before the step withdraws it
    assert calls["set head_q[1]=nan (corrected)"].endswith("fmi2SetReal failed with status 3 (error).")
    assert calls["set mode=-1 (corrected)"].endswith("fmi2SetInteger failed with status 3 (error).")
    assert calls["doStep 21"] == "ok" and calls["doStep 24"] == "ok"
    assert any("mode = -1 rejected" in line for line in lines)  # still logged


def test_the_good_values_of_a_partly_bad_call_are_stored(faults):
    calls, _, _ = faults
    assert calls["head_q[2] after the partly bad call"] == "0.5"


def test_a_unit_whose_initialisation_failed_refuses_every_step(faults):
    calls, _, lines = faults
    assert calls["set maps_path"] == "ok"  # the file is looked for at initialisation
    assert calls["exit init with missing maps"] == (
        "FMICallException: fmi2ExitInitializationMode failed with status 3 (error)."
    )
    assert ERROR2 in calls["step after failed init"] and ERROR2 in calls["step again after failed init"]
    assert any("the unit is not initialised: maps_path: /nonexistent/maps.npz" in line for line in lines)


def test_the_instance_keeps_running_with_its_good_values(faults):
    calls, record, _ = faults
    assert calls["set dt=-1"] == calls["set dt=nan"] == "FMICallException: fmi2SetReal failed with status 3 (error)."
    assert ERROR2 in calls["step after bad parameters"]
    steps = [v for k, v in calls.items() if k.startswith("doStep")]
    assert len(steps) == 30 and all(v == "ok" for v in steps)
    assert record["steps"] == 30 and record["outputs_finite"]
    # rejected values were not stored
    assert record["dt"] == 0.01 and record["mode"] == 1
    assert record["head_q1"] == pytest.approx(0.05 * math.sin(0.1 * 29))  # the schedule of fmu.hosts.inputs_at


# -- fmpy, FMI 3.0 ---------------------------------------------------------------------------------------------------


def test_fmi3_a_step_after_a_bad_call_returns_fmi3_error(faults3):
    calls, record, lines = faults3
    for call in ("set dt=-1", "set head_q[1]=nan", "set mode=99"):
        assert calls[call] == "ok"
    for step in ("step after bad parameters", "step after set head_q[1]=nan", "step after set mode=99"):
        assert ERROR3 in calls[step], step
    assert any(line.startswith("[ERROR]") and "head_q[1] = nan rejected" in line for line in lines)
    # corrected before the step: it runs; every regular step ran and nothing bad was stored
    assert all(calls[f"doStep {k}"] == "ok" for k in range(12))
    assert record["steps"] == 12 and record["dt"] == 0.01 and record["mode"] == 1
    assert record["head_q1"] == pytest.approx(0.05 * math.sin(0.1 * 11))


# -- libcosim, ecos (FMI 2.0) ----------------------------------------------------------------------------------------


def test_libcosim_discard_unit_a_step_with_a_bad_input_fails_until_it_is_corrected(faults_libcosim):
    calls, record, lines = faults_libcosim
    assert calls["step after bad parameter dt=-1"].startswith("failed")
    assert calls["step 1"].startswith("ok")
    # the override manipulator sets NaN before every step: every step fails, the unit does not step
    assert calls["step with head_q[1]=nan"] == "failed, steps=1"
    assert calls["step with head_q[1]=nan again"] == "failed, steps=1"
    assert calls["step with head_q[1]=0.2"] == "ok, steps=2"
    assert calls["step with mode=99"].startswith("failed") and calls["step with mode=1"].startswith("ok")
    assert record["head_q1"] == 0.2 and record["dt"] == 0.01
    # libcosim logs the unit's messages with their status
    assert any("status=error" in line and "head_q[1] = nan rejected" in line for line in lines)


def test_libcosim_with_the_default_unit_fails_the_step_and_survives(faults_libcosim_error):
    calls, record, lines = faults_libcosim_error
    assert calls["step 1"] == "ok, steps=1"
    assert calls["step with head_q[1]=nan"] == "failed, steps=1"
    # libcosim does not step an execution again after a model error, whatever the unit would do
    assert calls["step with head_q[1]=0.2"].startswith("failed")
    assert any("status=error" in line and "head_q[1] = nan rejected" in line for line in lines)


def test_ecos_ignores_the_failed_step_but_the_unit_does_not_step(faults_ecos):
    calls, record, _ = faults_ecos
    assert calls["step 0"] == "ok, t=0.01, steps=1"
    assert calls["step with head_q[1]=nan"] == "ok, t=0.02, steps=1"  # refused by the unit
    assert calls["step with head_q[1]=0.2"] == "ok, t=0.03, steps=3"  # the missed step is made up
    assert calls["step with mode=99"] == "ok, t=0.04, steps=3"
    assert calls["step after mode=99"] == "ok, t=0.05, steps=5"
    assert record["head_q1"] == 0.2 and record["mode"] == 1


# -- the rules, in this process --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def unit():
    u = BrainUnit()
    u.setup(0.0)
    u.initialize()
    return u


def _reject(unit, fn, *args):
    with pytest.raises(UnitError) as err:
        fn(*args)
    return unit.reject(err.value)


def test_rules_pending_errors(unit):
    q1, q2 = unit.offset["head_q"], unit.offset["head_q"] + 1
    out = unit.offset["head_velocity"]
    # corrected before the step: withdrawn
    msg = _reject(unit, unit.set_reals, [q1, q2], [math.nan, 0.25])
    assert msg.startswith("head_q[1] = nan rejected") and unit.real["head_q"][1] == 0.25
    unit.set_reals([q1], [0.1])
    assert unit.pending == []
    unit.do_step(0.0, 0.01)
    # not corrected: the step fails once and does not step, then the unit goes on
    _reject(unit, unit.set_value, "mode", 7)
    with pytest.raises(UnitError, match="mode = 7 rejected"):
        unit.do_step(0.01, 0.01)
    assert unit.steps == 1 and unit.other["mode"] == 0
    unit.do_step(0.01, 0.01)
    assert unit.steps == 2
    # nothing corrects setting an output
    _reject(unit, unit.set_reals, [out], [1.0])
    with pytest.raises(UnitError, match="head_velocity is an output"):
        unit.do_step(0.02, 0.01)


def test_a_step_too_long_for_one_call_is_refused_and_does_not_step():
    """A host's doStep(0, 1e6) at dt = 0.01 meant 10^8 internal steps: days of computing in one blocked call."""
    from fmu.brain_unit import MAX_STEPS_PER_CALL

    u = BrainUnit()
    u.setup(0.0)
    u.initialize()
    with pytest.raises(UnitError, match=f"would run 100000000 internal steps .* more than {MAX_STEPS_PER_CALL}"):
        u.do_step(0.0, 1e6)
    with pytest.raises(UnitError, match="t and the step size must be finite"):
        u.do_step(math.nan, 0.01)
    assert u.steps == 0
    u.do_step(0.0, 0.05)
    assert u.steps == 5


@pytest.mark.parametrize("where", ["folder", "under a file"])
def test_a_maps_save_path_that_cannot_be_written_fails_the_initialisation_not_the_terminate(tmp_path, where):
    (tmp_path / "notes.txt").write_text("a file")
    u = BrainUnit()
    u.setup(0.0)
    u.other["maps_save_path"] = str(tmp_path if where == "folder" else tmp_path / "notes.txt" / "sub" / "m.npz")
    expected = "is a folder, not a file" if where == "folder" else "notes.txt is a file, not a folder"
    with pytest.raises(UnitError, match=f"maps_save_path: .*{expected}"):
        u.initialize()
    assert not u.initialized and "maps_save_path" in u.init_error


def test_a_maps_save_path_in_folders_still_to_be_made_is_taken(tmp_path):
    u = BrainUnit()
    u.setup(0.0)
    u.other["maps_save_path"] = str(tmp_path / "new" / "deeper" / "m.npz")  # save_maps makes the folders
    u.initialize()
    assert u.initialized


def test_a_range_open_at_one_end_is_written_as_such():
    u = BrainUnit()
    u.setup(0.0)
    with pytest.raises(UnitError, match=r"seed = -5 rejected: allowed >= 0 \("):  # was "allowed 0..None"
        u.set_value("seed", -5)


def test_a_sensed_value_beyond_any_pose_of_the_robot_is_rejected_element_by_element():
    """A hand at 1e300 m or a joint at 50 rad is a broken sender (the bus rejects them too, lookreach.interfaces);
    the other values of the call are stored, and the step after fails until the value is corrected."""
    u = BrainUnit()
    u.setup(0.0)
    u.initialize()
    hand, q = u.offset["hand_pos"], u.offset["arm_q"]
    with pytest.raises(UnitError) as err:
        u.set_reals([hand, hand + 1, hand + 2, q + 6], [1e300, 0.25, -1e9, 50.0])
    message = str(err.value)
    assert "hand_pos[1] = 1e+300 rejected: must be within [-100.0, 100.0]" in message
    assert "(and 1 more values of hand_pos out of range in this call)" in message
    assert "arm_q[7] = 50.0 rejected: must be within [" in message
    assert u.real["hand_pos"].tolist() == [0.0, 0.25, 0.0] and u.real["arm_q"][6] == 0.0
    u.reject(err.value)
    u.set_reals([hand, q + 6], [0.5, 1.0])  # two of the three corrected: hand_pos[3] still fails the step
    with pytest.raises(UnitError, match="hand_pos") as failed:
        u.do_step(0.0, 0.01)
    assert "arm_q" not in str(failed.value) and u.steps == 0
    u.do_step(0.0, 0.01)  # reported once; the unit goes on with the values it kept
    assert u.steps == 1 and u.real["hand_pos"].tolist() == [0.5, 0.25, 0.0]
    # corrected in full before the step: it runs
    with pytest.raises(UnitError) as err:
        u.set_reals([hand + 1], [-200.0])
    u.reject(err.value)
    u.set_reals([hand + 1], [0.3])
    u.do_step(0.01, 0.01)
    assert u.steps == 2
    # the retina is clipped where it is used, not rejected: a pixel brighter than white is still an image
    u.set_reals([u.offset["retina"]], [1.5])
    assert u.real["retina"][0] == 1.5


@pytest.mark.parametrize("name", ["tau_field", "tau_burst", "tau_adapt"])
def test_a_time_constant_of_zero_is_refused_when_set_as_its_declared_range_says(name):
    """The model description said min = 0 for the time constants, and a 0 passed the set, to fail the initialisation;
    now the declared min is positive and a 0 fails the set."""
    u = BrainUnit()
    u.setup(0.0)
    assert u.vars[f"looking.{name}"].min > 0
    with pytest.raises(UnitError, match=rf"looking.{name} = 0.0 rejected: must be within \[0.0001, inf\]"):
        u.set_reals([u.offset[f"looking.{name}"]], [0.0])
    # FMI cannot write a bound that depends on another variable: one at most dt passes the set and the initialisation
    # says why it fails.
    u.set_reals([u.offset[f"looking.{name}"]], [u.vars[f"looking.{name}"].min])
    with pytest.raises(UnitError, match=r"must be larger than the step dt=0.01"):
        u.initialize()
    assert not u.initialized
