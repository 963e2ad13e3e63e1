"""CAREN's joint dynamics with Exudyn: one ``ObjectKinematicTree`` built from the Pinocchio model, PD joint servos
with gravity compensation, stepped one control period at a time by a solver that is kept between periods.

Tree: per Pinocchio joint j (in Pinocchio's order, so the tree's coordinate i is Pinocchio's q[i]) the joint type
(RevoluteX/Y/Z), the parent joint, the placement ``jointPlacements[j]`` (parent joint frame -> this joint frame) and the
body inertia ``inertias[j]`` (mass, centre of mass and rotational inertia about it, in the joint frame; the URDF's fixed
links, e.g. the hand, are already folded in by Pinocchio). Head and arm are two branches of the same tree.

Servo (per joint, Exudyn's built-in PD): tau = P (q_off - q) + D (qdot_off - qdot) + g(q0), with q_off/qdot_off the
joint reference and its velocity written per integration substep (``jointPositionOffsetVector`` /
``jointVelocityOffsetVector``) and g(q0) = ``pin.computeGeneralizedGravity`` at the substep's start
(``jointForceVector``). Gains follow from a servo bandwidth omega and damping ratio zeta per joint:
P = m_i omega^2, D = 2 zeta m_i omega, with m_i the diagonal of the joint-space mass matrix at the rest posture.

Integration: implicit generalised-alpha (``MainSolverImplicitSecondOrder``), ``substeps`` steps per period. The solver
is initialised once; each period moves the end of the solver's time window on by one period and calls ``SolveSteps``,
which continues from the current state. This gives the same trajectory as ``mbs.SolveDynamic(...,
updateInitialValues=True)`` per period (checked in the tests) without its set-up cost on every call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pinocchio as pin

_JOINT_TYPES = {
    "JointModelRX": exu.JointType.RevoluteX,
    "JointModelRY": exu.JointType.RevoluteY,
    "JointModelRZ": exu.JointType.RevoluteZ,
}


@dataclass(frozen=True)
class ServoConfig:
    """Joint servo and integrator settings."""

    bandwidth: float = 60.0  # omega [rad/s] of the PD servo loop of every joint
    damping_ratio: float = 1.0  # zeta (critically damped: no overshoot on a step of the reference)
    substeps: int = 2  # implicit integration steps per control period
    spectral_radius: float = 0.8  # generalised-alpha numerical damping (rho_inf)


def tree_parameters(model: pin.Model) -> dict:
    """The ObjectKinematicTree lists (joint types, parents, HTs, inertias) of a Pinocchio model of 1-DoF joints."""
    types, parents, hts, inertias, coms, masses = [], [], [], [], [], []
    for j in range(1, model.njoints):
        short = model.joints[j].shortname()
        if short not in _JOINT_TYPES:
            raise ValueError(f"joint {model.names[j]!r}: {short} has no Exudyn counterpart (use axis-aligned joints)")
        if model.joints[j].idx_q != j - 1:
            raise ValueError("tree_parameters expects one coordinate per joint in joint order")
        types.append(_JOINT_TYPES[short])
        parents.append(model.parents[j] - 1)  # Pinocchio's universe (0) is Exudyn's base (-1)
        hts.append(model.jointPlacements[j].homogeneous.copy())
        inertia = model.inertias[j]
        masses.append(float(inertia.mass))
        coms.append(inertia.lever.copy())
        inertias.append(inertia.inertia.copy())
    return {
        "jointTypes": types,
        "linkParents": parents,
        "jointHTs": hts,
        "linkInertiasCOM": inertias,
        "linkCOMs": coms,
        "linkMasses": masses,
    }


class Multibody:
    """The Exudyn system of the robot's joints. ``q``/``qdot`` are in Pinocchio's coordinate order."""

    def __init__(
        self,
        model: pin.Model,
        q0: np.ndarray,
        dt: float,
        servo: ServoConfig = ServoConfig(),
        q_rest: np.ndarray | None = None,
        sensor_frames: dict[str, str] | None = None,
    ) -> None:
        self.model = model
        self.data = model.createData()
        self.dt = float(dt)
        self.servo = servo
        n = model.nv
        q_rest = q0 if q_rest is None else q_rest
        m_diag = np.diag(pin.crba(model, self.data, np.asarray(q_rest, float))).copy()
        self.P = m_diag * servo.bandwidth**2
        self.D = 2.0 * servo.damping_ratio * m_diag * servo.bandwidth

        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        params = tree_parameters(model)
        self.node = self.mbs.AddNode(
            eii.NodeGenericODE2(
                referenceCoordinates=[0.0] * n,
                initialCoordinates=list(map(float, q0)),
                initialCoordinates_t=[0.0] * n,
                numberOfODE2Coordinates=n,
            )
        )
        self.tree = self.mbs.AddObject(
            eii.ObjectKinematicTree(
                nodeNumber=self.node,
                jointTypes=params["jointTypes"],
                linkParents=params["linkParents"],
                jointHTs=params["jointHTs"],
                linkInertiasCOM=exu.Matrix3DList(params["linkInertiasCOM"]),
                linkCOMs=exu.Vector3DList(params["linkCOMs"]),
                linkMasses=params["linkMasses"],
                baseOffset=[0.0, 0.0, 0.0],
                gravity=list(map(float, model.gravity.linear)),
                jointForceVector=[0.0] * n,
                jointPositionOffsetVector=list(map(float, q0)),
                jointVelocityOffsetVector=[0.0] * n,
                jointPControlVector=self.P.tolist(),
                jointDControlVector=self.D.tolist(),
                visualization=eii.VObjectKinematicTree(show=False),
            )
        )
        # Sensors of frame origins (in the tree's own kinematics), e.g. to compare the hand with Pinocchio's.
        self.sensors: dict[str, int] = {}
        for name, frame in (sensor_frames or {}).items():
            fid = model.getFrameId(frame)
            f = model.frames[fid]
            self.sensors[name] = self.mbs.AddSensor(
                eii.SensorKinematicTree(
                    objectNumber=self.tree,
                    linkNumber=int(f.parentJoint) - 1,
                    localPosition=list(map(float, f.placement.translation)),
                    storeInternal=False,
                    writeToFile=False,
                    outputVariableType=exu.OutputVariableType.Position,
                )
            )
        self.mbs.Assemble()

        ss = exu.SimulationSettings()
        ss.timeIntegration.numberOfSteps = 1
        ss.timeIntegration.startTime = 0.0
        ss.timeIntegration.endTime = self.dt / servo.substeps  # sets the step size h = dt / substeps
        ss.timeIntegration.verboseMode = 0
        ss.timeIntegration.generalizedAlpha.spectralRadius = servo.spectral_radius
        ss.timeIntegration.newton.useModifiedNewton = True
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 1e9
        ss.show.computationTime = False
        ss.show.statistics = False
        ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
        self.settings = ss
        self.solver = exu.MainSolverImplicitSecondOrder()
        self.solver.InitializeSolver(self.mbs, ss)
        self.time = 0.0

    # ---- state ---------------------------------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        return np.asarray(self.mbs.systemData.GetODE2Coordinates())

    @property
    def qdot(self) -> np.ndarray:
        return np.asarray(self.mbs.systemData.GetODE2Coordinates_t())

    def stopping_point(self) -> np.ndarray:
        """Where the servos bring the joints to rest without overshoot: q + qdot / r, r the slow rate of the PD loop,
        r = omega (zeta - sqrt(zeta^2 - 1)) (omega for the default critically damped servo; zeta omega, the decay of
        the envelope, when underdamped). A reference frozen at the current q instead is passed and rung back to (for
        zeta = 1 the velocity changes sign and takes about twice as long to die out)."""
        w, z = self.servo.bandwidth, self.servo.damping_ratio
        rate = w * (z - math.sqrt(z * z - 1.0)) if z >= 1.0 else w * z
        return self.q + self.qdot / rate

    def sensor_position(self, name: str) -> np.ndarray:
        return np.asarray(self.mbs.GetSensorValues(self.sensors[name]))

    def set_state(self, q: np.ndarray, qdot: np.ndarray | None = None, time: float = 0.0) -> None:
        """Overwrite the joint state and the time (used by reset); the servo reference is set to hold ``q``."""
        q = np.asarray(q, float)
        qdot = np.zeros_like(q) if qdot is None else np.asarray(qdot, float)
        sd = self.mbs.systemData
        for config in (exu.ConfigurationType.Current, exu.ConfigurationType.Initial, exu.ConfigurationType.StartOfStep):
            sd.SetODE2Coordinates(q.tolist(), configuration=config)
            sd.SetODE2Coordinates_t(qdot.tolist(), configuration=config)
            sd.SetODE2Coordinates_tt([0.0] * len(q), configuration=config)
        self.mbs.SetObjectParameter(self.tree, "jointPositionOffsetVector", q)
        self.mbs.SetObjectParameter(self.tree, "jointVelocityOffsetVector", qdot)
        # Held by the servo with gravity compensated: the initial accelerations the solver computes are then zero.
        self.mbs.SetObjectParameter(
            self.tree, "jointForceVector", pin.computeGeneralizedGravity(self.model, self.data, q)
        )
        # Restart the integrator from this state (the generalised-alpha algorithmic accelerations are recomputed).
        self.time = float(time)
        self.solver.it.startTime = self.time
        self.solver.it.endTime = self.time
        self.solver.it.currentTime = self.time
        self.solver.InitializeSolverInitialConditions(self.mbs, self.settings)

    # ---- stepping ------------------------------------------------------------------------------------------------
    def step(self, q_ref: np.ndarray, qdot_ref: np.ndarray) -> None:
        """Advance one control period along the joint reference ramp q_ref + qdot_ref (t - t0).

        Exudyn holds the offsets constant during a ``SolveSteps`` call, so each integration substep gets the
        reference at its end (the implicit integrator balances the servo force at the end of the step, so the joint
        lands on the ramp instead of lagging it by half a step) and the gravity torques g(q) at its start.
        """
        mbs, solver, settings = self.mbs, self.solver, self.settings
        h = self.dt / self.servo.substeps
        q_ref = np.asarray(q_ref, float)
        qdot_ref = np.asarray(qdot_ref, float)
        t0 = self.time
        for k in range(self.servo.substeps):
            self._servo_inputs(q_ref + qdot_ref * ((k + 1) * h), qdot_ref)
            # The solver keeps its step size and state; moving the end of its window on lets SolveSteps continue.
            solver.it.endTime = t0 + (k + 1) * h
            if not solver.SolveSteps(mbs, settings):
                raise RuntimeError(f"Exudyn: the implicit solver did not converge at t = {solver.it.currentTime:.4f} s")
        self.time = t0 + self.dt

    def _servo_inputs(self, q_des: np.ndarray, qdot_des: np.ndarray) -> None:
        """One substep's PD set-points and gravity compensation at the current coordinates."""
        mbs, tree = self.mbs, self.tree
        q = np.asarray(mbs.systemData.GetODE2Coordinates())
        mbs.SetObjectParameter(tree, "jointPositionOffsetVector", q_des)
        mbs.SetObjectParameter(tree, "jointVelocityOffsetVector", qdot_des)
        mbs.SetObjectParameter(tree, "jointForceVector", pin.computeGeneralizedGravity(self.model, self.data, q))

    def step_reference(self, q_ref: np.ndarray, qdot_ref: np.ndarray) -> None:
        """The same period as :meth:`step`, but each substep solved by ``mbs.SolveDynamic(...,
        updateInitialValues=True)``, which sets up a new solver every call: the slow, obviously-correct way (the
        tests compare :meth:`step` with it; the benchmark uses it as the baseline)."""
        mbs, ss = self.mbs, self.settings
        h = self.dt / self.servo.substeps
        t0 = self.time
        for k in range(self.servo.substeps):
            self._servo_inputs(q_ref + qdot_ref * ((k + 1) * h), qdot_ref)
            ss.timeIntegration.startTime = t0 + k * h
            ss.timeIntegration.endTime = t0 + (k + 1) * h
            mbs.SolveDynamic(ss, updateInitialValues=True)
        ss.timeIntegration.startTime = 0.0
        ss.timeIntegration.endTime = h
        self.time = t0 + self.dt
