"""Writes ``caren.urdf`` (beside this file): the project's model of CAREN, the table and the robot frame.

The URDF is the single source of truth at run time (Pinocchio loads it, the Exudyn tree and the renderer are built from
what Pinocchio and the URDF say). This script only exists so that the numbers behind the file are written down once,
with their reasons; ``tests/body/test_model.py`` checks that the committed file equals its output.

Run: ``python body/models/build_urdf.py`` (no third-party imports).

Layout (base_link: x forward over the table, y to the left, z up; the table top is the plane z = 0):

- table: x in [0, 1.1] m, y in [-0.6, 0.6] m, the robot's head stands behind its front edge (x = 0).
- head: a mast at x = -0.08 m carries a pan (about z) / tilt (about the pan link's y; positive tilt looks down) unit;
  the camera sits 0.77 m above the table, so the workspace x in [0.4, 0.8], y in [-0.3, 0.3] lies 45..66 deg below the
  horizon and within +-41 deg of pan.
- arm: a KUKA LWR 4+ mounted on its side from a column at the right edge of the table (y < 0), base axis along +y, so
  that the shoulder (the intersection of joints 1 and 2) hangs 0.82 m above the table over the right edge of the
  workspace (x = 0.6, y = -0.22). With the hand pointing down and the tool point 0.10 m above the table, the wrist
  centre stays 0.48 m below the shoulder, so every workspace point is 0.48..0.74 m from the shoulder: the elbow works
  between about 40 and 105 deg, away from the stretched singularity (0 deg) and its limit (120 deg). Because every
  part of the arm's base lies above the camera, it never hides the table from the camera.

LWR 4+ kinematics (standard DH, a_i = 0): d = (0.3105, 0, 0.40, 0, 0.39, 0, 0.078) m, alpha = (+90, -90, -90, +90, +90,
-90, 0) deg. With T_i = Rz(q_i) Tz(d_i) Rx(alpha_i), link frame i is the DH frame i-1 turned by Rz(q_i), and the URDF
origin of joint i+1 in link i is Tz(d_i) Rx(alpha_i): every joint axis is the local z axis (aligned, so Pinocchio uses
JointModelRZ and Exudyn RevoluteZ). Masses are iiwa-7-like (the LWR's are not published); inertias are solid cylinders.
"""

from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
URDF_PATH = HERE / "caren.urdf"

DH_D = (0.3105, 0.0, 0.40, 0.0, 0.39, 0.0, 0.078)
DH_ALPHA_DEG = (90.0, -90.0, -90.0, 90.0, 90.0, -90.0, 0.0)
LIMIT_DEG = (170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0)
VELOCITY_DEG_S = (110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0)
EFFORT_NM = (176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0)
MASS_KG = (4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3)

# Where the arm base sits (see the module docstring): its z axis points along +y of base_link.
ARM_BASE_XYZ = (0.60, -0.5305, 0.82)
ARM_BASE_RPY = (-math.pi / 2, 0.0, 0.0)
# Hand: palm + three fingers (Schunk SDH sized: 0.09 m across, 0.17 m long); the tool point is between the fingertips.
HAND_TCP_OFFSET = 0.16
HAND_MASS = 1.6

GREY = (0.62, 0.63, 0.65, 1.0)
DARK_GREY = (0.30, 0.30, 0.32, 1.0)
MAGENTA = (0.90, 0.10, 0.85, 1.0)
TABLE = (0.76, 0.74, 0.70, 1.0)
BLACK = (0.08, 0.08, 0.08, 1.0)


def _f(x: float) -> str:
    # 12 significant digits: exact enough for 1e-9 m checks, stable text for the drift test.
    return f"{x:.12g}" if abs(x) > 1e-15 else "0"


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def cylinder_inertia(m: float, r: float, length: float, axis: str) -> tuple[float, float, float]:
    """Principal moments (ixx, iyy, izz) of a solid cylinder of mass m, radius r, length l along ``axis``."""
    along = 0.5 * m * r * r
    across = m * (3 * r * r + length * length) / 12.0
    return {"x": (along, across, across), "y": (across, along, across), "z": (across, across, along)}[axis]


def inertial(m: float, com, moments) -> str:
    ixx, iyy, izz = moments
    return (
        f'    <inertial>\n      <origin xyz="{_vec(com)}" rpy="0 0 0"/>\n      <mass value="{_f(m)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>\n    </inertial>\n'
    )


def visual(geometry: str, material: str, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return (
        f'    <visual>\n      <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
        f'      <geometry>{geometry}</geometry>\n      <material name="{material}"/>\n    </visual>\n'
    )


def cyl(r: float, length: float) -> str:
    return f'<cylinder radius="{_f(r)}" length="{_f(length)}"/>'


def box(x: float, y: float, z: float) -> str:
    return f'<box size="{_vec((x, y, z))}"/>'


def sphere(r: float) -> str:
    return f'<sphere radius="{_f(r)}"/>'


def link(name: str, body: str = "") -> str:
    return f'  <link name="{name}">\n{body}  </link>\n'


def fixed(name: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return (
        f'  <joint name="{name}" type="fixed">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n  </joint>\n'
    )


def revolute(name, parent, child, xyz, rpy, axis, lower, upper, velocity, effort) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n    <axis xyz="{_vec(axis)}"/>\n'
        f'    <limit lower="{_f(lower)}" upper="{_f(upper)}" velocity="{_f(velocity)}" effort="{_f(effort)}"/>\n'
        f"  </joint>\n"
    )


# Per LWR link: visuals in the link frame (frame i = DH frame i-1 after Rz(q_i)) and (mass, com, cylinder) for the
# inertia. Odd links (1, 3, 5) run along their z axis to the next joint; even links (2, 4, 6) are the joint housings
# whose next link leaves along -sin(alpha_i) y (Rx(alpha_i) turns z into (0, -sin alpha, cos alpha)).
ROT_Z_TO_Y = (-math.pi / 2, 0.0, 0.0)
LWR_LINKS = [
    # link 1: from the base housing (z = 0.11) up to the shoulder (z = 0.3105)
    ([(cyl(0.065, 0.15), (0, 0, 0.185), (0, 0, 0))], (0, 0, 0.20), (0.065, 0.20, "z")),
    # link 2: shoulder housing; the upper arm leaves along +y
    (
        [(sphere(0.075), (0, 0, 0), (0, 0, 0)), (cyl(0.062, 0.10), (0, 0.06, 0), ROT_Z_TO_Y)],
        (0, 0.06, 0),
        (0.07, 0.2, "y"),
    ),
    # link 3: upper arm up to the elbow (z = 0.40)
    ([(cyl(0.06, 0.26), (0, 0, 0.23), (0, 0, 0))], (0, 0, 0.25), (0.06, 0.26, "z")),
    # link 4: elbow housing; the forearm leaves along -y
    (
        [(sphere(0.068), (0, 0, 0), (0, 0, 0)), (cyl(0.057, 0.10), (0, -0.06, 0), ROT_Z_TO_Y)],
        (0, -0.06, 0),
        (0.06, 0.2, "y"),
    ),
    # link 5: forearm up to the wrist (z = 0.39)
    ([(cyl(0.055, 0.25), (0, 0, 0.215), (0, 0, 0))], (0, 0, 0.23), (0.055, 0.25, "z")),
    # link 6: wrist housing (joints 6 and 7 intersect at its origin)
    ([(sphere(0.06), (0, 0, 0), (0, 0, 0))], (0, 0.01, 0), (0.06, 0.10, "y")),
    # link 7: flange (z = 0.078)
    ([(cyl(0.045, 0.05), (0, 0, 0.053), (0, 0, 0))], (0, 0, 0.055), (0.045, 0.05, "z")),
]


def build() -> str:
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Generated by body/models/build_urdf.py; edit that script, not this file. -->\n",
    ]
    parts.append('<robot name="caren">\n')
    for name, rgba in (
        ("grey", GREY),
        ("dark_grey", DARK_GREY),
        ("magenta", MAGENTA),
        ("table", TABLE),
        ("black", BLACK),
    ):
        parts.append(f'  <material name="{name}"><color rgba="{_vec(rgba)}"/></material>\n')

    parts.append(link("base_link"))

    # Table: top at z = 0; 1.1 x 1.2 m plate, 4 cm thick, four legs down to the floor at z = -0.75.
    legs = "".join(
        visual(box(0.05, 0.05, 0.71), "dark_grey", (sx * 0.50, sy * 0.55, -0.395)) for sx in (-1, 1) for sy in (-1, 1)
    )
    parts.append(link("table", visual(box(1.1, 1.2, 0.04), "table", (0, 0, 0)) + legs))
    parts.append(fixed("table_joint", "base_link", "table", (0.55, 0.0, -0.02)))

    # Head: mast from the floor to the pan unit; pan about z, tilt about the pan link's y (positive = looking down).
    # Visuals that cross the table plane are split there: the renderer draws what is below the table top first.
    parts.append(
        link(
            "head_mast",
            visual(cyl(0.025, 0.75), "dark_grey", (0, 0, -0.375)) + visual(cyl(0.025, 0.66), "dark_grey", (0, 0, 0.33)),
        )
    )
    parts.append(fixed("head_mast_joint", "base_link", "head_mast", (-0.08, 0.0, 0.0)))
    parts.append(
        link(
            "head_pan_link",
            inertial(0.6, (0, 0, 0.03), cylinder_inertia(0.6, 0.05, 0.06, "z"))
            + visual(box(0.07, 0.12, 0.05), "dark_grey", (0, 0, 0.035)),
        )
    )
    parts.append(
        revolute(
            "head_pan",
            "head_mast",
            "head_pan_link",
            (0, 0, 0.66),
            (0, 0, 0),
            (0, 0, 1),
            math.radians(-100),
            math.radians(100),
            5.0,
            10.0,
        )
    )
    parts.append(
        link(
            "head_tilt_link",
            inertial(0.4, (0.03, 0, 0.02), cylinder_inertia(0.4, 0.035, 0.10, "x"))
            + visual(box(0.09, 0.07, 0.06), "dark_grey", (0.02, 0, 0.03)),
        )
    )
    parts.append(
        revolute(
            "head_tilt",
            "head_pan_link",
            "head_tilt_link",
            (0, 0, 0.08),
            (0, 0, 0),
            (0, 1, 0),
            math.radians(-30),
            math.radians(95),
            5.0,
            10.0,
        )
    )
    parts.append(link("camera_link", visual(cyl(0.018, 0.03), "black", (0.015, 0, 0), (0, math.pi / 2, 0))))
    parts.append(fixed("camera_joint", "head_tilt_link", "camera_link", (0.06, 0.0, 0.03)))
    # ROS optical convention: z forward, x right, y down.
    parts.append(link("camera_optical_frame"))
    parts.append(
        fixed(
            "camera_optical_joint", "camera_link", "camera_optical_frame", (0, 0, 0), (-math.pi / 2, 0.0, -math.pi / 2)
        )
    )

    # Arm column beside the table (outside its right edge) and the bracket that carries the LWR base.
    parts.append(
        link(
            "arm_column",
            visual(box(0.10, 0.10, 0.75), "dark_grey", (0, 0, -0.375))
            + visual(box(0.10, 0.10, 0.93), "dark_grey", (0, 0, 0.465))
            + visual(box(0.12, 0.10, 0.14), "dark_grey", (0, 0.10, 0.82)),
        )
    )
    parts.append(fixed("arm_column_joint", "base_link", "arm_column", (ARM_BASE_XYZ[0], -0.68, 0.0)))
    parts.append(link("lwr_base_link", visual(cyl(0.07, 0.11), "grey", (0, 0, 0.055))))
    parts.append(fixed("lwr_base_joint", "base_link", "lwr_base_link", ARM_BASE_XYZ, ARM_BASE_RPY))

    parent = "lwr_base_link"
    xyz, rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    for i in range(7):
        visuals, com, (r, length, axis) = LWR_LINKS[i]
        body = inertial(MASS_KG[i], com, cylinder_inertia(MASS_KG[i], r, length, axis))
        body += "".join(visual(g, "grey", p, o) for g, p, o in visuals)
        name = f"lwr_link_{i + 1}"
        parts.append(link(name, body))
        lim = math.radians(LIMIT_DEG[i])
        parts.append(
            revolute(
                f"lwr_joint_{i + 1}",
                parent,
                name,
                xyz,
                rpy,
                (0, 0, 1),
                -lim,
                lim,
                math.radians(VELOCITY_DEG_S[i]),
                EFFORT_NM[i],
            )
        )
        parent = name
        xyz, rpy = (0.0, 0.0, DH_D[i]), (math.radians(DH_ALPHA_DEG[i]), 0.0, 0.0)

    parts.append(link("lwr_flange"))
    parts.append(fixed("lwr_flange_joint", "lwr_link_7", "lwr_flange", xyz, rpy))

    # Hand: palm cylinder and three fingers, all magenta (the only magenta thing in the world: the hand-colour cue).
    fingers = "".join(
        visual(
            box(0.022, 0.022, 0.075),
            "magenta",
            (0.03 * math.cos(math.radians(a)), 0.03 * math.sin(math.radians(a)), 0.1375),
        )
        for a in (0.0, 120.0, 240.0)
    )
    hand_body = inertial(HAND_MASS, (0, 0, 0.06), cylinder_inertia(HAND_MASS, 0.045, 0.12, "z"))
    hand_body += visual(cyl(0.045, 0.10), "magenta", (0, 0, 0.05)) + fingers
    parts.append(link("sdh_hand", hand_body))
    parts.append(fixed("sdh_hand_joint", "lwr_flange", "sdh_hand"))
    parts.append(link("hand_tcp"))
    parts.append(fixed("hand_tcp_joint", "sdh_hand", "hand_tcp", (0, 0, HAND_TCP_OFFSET)))
    parts.append("</robot>\n")
    return "".join(parts)


if __name__ == "__main__":
    URDF_PATH.write_text(build())
    print(f"wrote {URDF_PATH}")
