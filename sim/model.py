"""The PhantomX as a URDF generated from :class:`~robot_core.config.RobotConfig`, and its loader.

Frames and joint conventions are those of :mod:`robot_core.kinematics.leg`, so that the
PyBullet foot link sits exactly where ``BodyKinematics.fk`` puts the foot:

- ``body`` (the base link): origin at the body centre in the plane of the coxa joints,
  x forward, y left, z up; the body plate is a box centred on it.
- ``<LEG>_coxa`` joint: origin at the mount ``(x, y, 0)`` with the mount yaw, axis +z. The
  coxa link frame is the leg frame turned by the coxa angle; its box runs along +x.
- ``<LEG>_femur`` joint: at ``x = coxa_m`` of the coxa link, axis −y, so a positive angle lifts
  the knee; 0 is a horizontal femur. The femur box runs along +x.
- ``<LEG>_tibia`` joint: at ``x = femur_m`` of the femur link, axis −y, so a positive angle
  opens the knee; 0 is the tibia at a right angle to the femur. The tibia runs along −z.
- ``<LEG>_foot`` link: fixed at ``z = −tibia_m`` of the tibia link (the FK foot point), with a
  sphere of radius ``config.sim.foot_radius_m`` centred on it. The ground under a standing foot
  is therefore ``foot_radius_m`` below the FK foot point.

Masses come from ``config.mass``; the foot sphere's mass is taken out of the tibia's so the
total equals ``config.mass.total_kg``. Inertias are those of uniform boxes and spheres.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import pybullet as p

from robot_core.config import RobotConfig
from robot_core.model import JOINT_NAMES, LEG_NAMES

BODY_LINK = "body"
FOOT_MASS_KG = 0.005
"""Mass of each foot sphere (kg), taken out of the tibia's mass."""

# Cross-sections (m) of the segment collision boxes: (width along y, height along z) for the
# coxa and femur, (x, y) for the tibia. Roughly the AX-12A servo and bracket sizes.
COXA_SECTION_M = (0.032, 0.030)
FEMUR_SECTION_M = (0.026, 0.030)
TIBIA_SECTION_M = (0.020, 0.024)
TIBIA_FOOT_GAP_M = 0.012
"""The tibia box stops this far above the foot sphere so only the sphere touches the floor."""

_COLORS = {
    "body": "0.15 0.15 0.18 1",
    "coxa": "0.25 0.25 0.30 1",
    "femur": "0.75 0.35 0.10 1",
    "tibia": "0.80 0.80 0.85 1",
    "foot": "0.10 0.10 0.10 1",
}


def link_names(leg: str) -> tuple[str, str, str, str]:
    """Names of the coxa, femur, tibia and foot links of ``leg`` (e.g. ``"RF_foot"``)."""
    return (f"{leg}_coxa", f"{leg}_femur", f"{leg}_tibia", f"{leg}_foot")


def _v(*values: float) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _box_inertia(mass: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (
        mass * (sy * sy + sz * sz) / 12.0,
        mass * (sx * sx + sz * sz) / 12.0,
        mass * (sx * sx + sy * sy) / 12.0,
    )


def _box_link(
    name: str,
    mass: float,
    center: tuple[float, float, float],
    size: tuple[float, float, float],
    color: str,
) -> str:
    ixx, iyy, izz = _box_inertia(mass, *size)
    origin = f'<origin xyz="{_v(*center)}" rpy="0 0 0"/>'
    geometry = f'<geometry><box size="{_v(*size)}"/></geometry>'
    return (
        f"  <link name={quoteattr(name)}>\n"
        f'    <inertial>{origin}<mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'
        f"</inertial>\n"
        f"    <visual>{origin}{geometry}<material name={quoteattr(name + '_mat')}>"
        f'<color rgba="{color}"/></material></visual>\n'
        f"    <collision>{origin}{geometry}</collision>\n"
        f"  </link>\n"
    )


def _sphere_link(name: str, mass: float, radius: float, color: str) -> str:
    inertia = 0.4 * mass * radius * radius
    geometry = f'<geometry><sphere radius="{radius:.9g}"/></geometry>'
    return (
        f"  <link name={quoteattr(name)}>\n"
        f'    <inertial><origin xyz="0 0 0"/><mass value="{mass:.9g}"/>'
        f'<inertia ixx="{inertia:.9g}" ixy="0" ixz="0" iyy="{inertia:.9g}" iyz="0" '
        f'izz="{inertia:.9g}"/></inertial>\n'
        f"    <visual>{geometry}<material name={quoteattr(name + '_mat')}>"
        f'<color rgba="{color}"/></material></visual>\n'
        f"    <collision>{geometry}</collision>\n"
        f"  </link>\n"
    )


def _joint(
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    yaw: float,
    axis: str | None,
    limits: tuple[float, float] = (0.0, 0.0),
    effort: float = 0.0,
    velocity: float = 0.0,
) -> str:
    kind = "fixed" if axis is None else "revolute"
    text = (
        f'  <joint name={quoteattr(name)} type="{kind}">\n'
        f"    <parent link={quoteattr(parent)}/><child link={quoteattr(child)}/>\n"
        f'    <origin xyz="{_v(*xyz)}" rpy="0 0 {yaw:.17g}"/>\n'
    )
    if axis is not None:
        text += (
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit lower="{limits[0]:.17g}" upper="{limits[1]:.17g}" '
            f'effort="{effort:.9g}" velocity="{velocity:.9g}"/>\n'
        )
    return text + "  </joint>\n"


def robot_urdf(config: RobotConfig) -> str:
    """The URDF text of the hexapod described by ``config`` (see the module doc for frames)."""
    leg, body, mass = config.leg, config.body, config.mass
    effort, velocity = config.servo.stall_torque_nm, config.servo.no_load_speed_rad_s
    tibia_box_len = leg.tibia_m - config.sim.foot_radius_m - TIBIA_FOOT_GAP_M
    if tibia_box_len <= 0.0:
        raise ValueError("tibia too short for its foot sphere")
    parts = [
        f'<?xml version="1.0"?>\n<robot name={quoteattr(config.robot_id)}>\n',
        _box_link(
            BODY_LINK,
            mass.body_kg,
            (0.0, 0.0, 0.0),
            (body.length_m, body.width_m, body.thickness_m),
            _COLORS["body"],
        ),
    ]
    for i, leg_name in enumerate(LEG_NAMES):
        coxa, femur, tibia, foot = link_names(leg_name)
        mx, my = body.mount_xy_m[i]
        parts += [
            _box_link(
                coxa,
                mass.coxa_kg,
                (leg.coxa_m / 2.0, 0.0, 0.0),
                (leg.coxa_m, *COXA_SECTION_M),
                _COLORS["coxa"],
            ),
            _box_link(
                femur,
                mass.femur_kg,
                (leg.femur_m / 2.0, 0.0, 0.0),
                (leg.femur_m, *FEMUR_SECTION_M),
                _COLORS["femur"],
            ),
            _box_link(
                tibia,
                mass.tibia_kg - FOOT_MASS_KG,
                (0.0, 0.0, -tibia_box_len / 2.0),
                (*TIBIA_SECTION_M, tibia_box_len),
                _COLORS["tibia"],
            ),
            _sphere_link(foot, FOOT_MASS_KG, config.sim.foot_radius_m, _COLORS["foot"]),
            _joint(
                JOINT_NAMES[3 * i],
                BODY_LINK,
                coxa,
                (mx, my, 0.0),
                body.mount_yaw_rad[i],
                "0 0 1",
                leg.coxa_limits_rad,
                effort,
                velocity,
            ),
            _joint(
                JOINT_NAMES[3 * i + 1],
                coxa,
                femur,
                (leg.coxa_m, 0.0, 0.0),
                0.0,
                "0 -1 0",
                leg.femur_limits_rad,
                effort,
                velocity,
            ),
            _joint(
                JOINT_NAMES[3 * i + 2],
                femur,
                tibia,
                (leg.femur_m, 0.0, 0.0),
                0.0,
                "0 -1 0",
                leg.tibia_limits_rad,
                effort,
                velocity,
            ),
            _joint(f"{leg_name}_foot_mount", tibia, foot, (0.0, 0.0, -leg.tibia_m), 0.0, None),
        ]
    parts.append("</robot>\n")
    return "".join(parts)


@dataclass(frozen=True)
class RobotHandles:
    """PyBullet indices of a loaded hexapod.

    ``joint_indices`` are the 18 revolute joints in the project's joint order; ``foot_links``
    the six foot links in leg order; ``link_names`` maps every link index (−1 is the body) to
    its URDF name.
    """

    body_id: int
    joint_indices: tuple[int, ...]
    foot_links: tuple[int, ...]
    link_names: dict[int, str]

    @functools.cached_property
    def foot_slot(self) -> dict[int, int]:
        """Leg index (leg order) of each foot link index."""
        return {link: i for i, link in enumerate(self.foot_links)}


def load_robot(
    client_id: int,
    urdf_path: Path,
    base_position_m: tuple[float, float, float] = (0, 0, 0),
    fixed_base: bool = False,
    quaternion_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
) -> RobotHandles:
    """Load the URDF at ``urdf_path`` into ``client_id`` with the body at ``base_position_m``,
    oriented ``quaternion_xyzw`` (default: level, facing +x)."""
    body_id = p.loadURDF(
        str(urdf_path),
        basePosition=base_position_m,
        baseOrientation=quaternion_xyzw,
        useFixedBase=fixed_base,
        flags=p.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=client_id,
    )
    names: dict[int, str] = {-1: BODY_LINK}
    by_joint: dict[str, int] = {}
    for j in range(p.getNumJoints(body_id, physicsClientId=client_id)):
        info = p.getJointInfo(body_id, j, physicsClientId=client_id)
        by_joint[info[1].decode()] = j
        names[j] = info[12].decode()
    by_link = {name: index for index, name in names.items()}
    joints = tuple(by_joint[name] for name in JOINT_NAMES)
    feet = tuple(by_link[link_names(leg)[3]] for leg in LEG_NAMES)
    return RobotHandles(body_id, joints, feet, names)
