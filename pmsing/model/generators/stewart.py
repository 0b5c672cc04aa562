"""A parametric 6-UPS Gough–Stewart platform as a closed-chain URDF or MJCF text (trusted code).

The default :class:`StewartDesign` is ``robots/stewart_platform.urdf`` (and ``.xml``): semi-regular
hexagons, base joints on a circle of radius 0.50 m in pairs centred at 0°, 120°, 240° (±15°),
platform joints on a circle of radius 0.30 m in pairs centred at 60°, 180°, 300° (∓15°), home height
0.70 m. Each leg: universal joint at the base (two revolute joints through a massless cross), a
cylinder housing (4 kg, COM 0.20 m above the U joint), an active prismatic joint whose position is
the leg length (stroke 0.55 m … 1.15 m), a piston rod (2 kg, COM 0.25 m below the S joint), and a
spherical joint at the platform, the 3-D point closure. Platform: 25 kg disk carried in the tree by
a floating joint whose origin is the home pose. Actuator forces [−3000, 4000] N.

Studies vary the design (``robot: {generator: stewart, base_radius: ...}``; the ranges accepted are
``StewartDesign.RANGES``). Rotating the platform by 90° about the vertical at home height is a
Type-II singular pose of every semi-regular design of this pairing (Fichter's singularity), so one
path library serves every design.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class StewartDesign:
    """Geometry (m, degrees), strokes (m), masses (kg) and force range (N) of the platform."""

    base_radius: float = 0.50
    platform_radius: float = 0.30
    half_pair_angle_deg: float = 15.0
    home_height: float = 0.70
    stroke: tuple = (0.55, 1.15)
    force_range: tuple = (-3000.0, 4000.0)
    housing: dict = dataclasses.field(default_factory=lambda: {"mass": 4.0, "com": 0.20, "length": 0.50, "radius": 0.035})
    rod: dict = dataclasses.field(default_factory=lambda: {"mass": 2.0, "com": 0.25, "length": 0.50, "radius": 0.018})
    platform: dict = dataclasses.field(default_factory=lambda: {"mass": 25.0, "radius": 0.32, "thickness": 0.04})
    joint_damping: dict = dataclasses.field(default_factory=lambda: {"revolute": 0.0, "prismatic": 0.0})

    #: Parameters a study may set, with their accepted ranges.
    RANGES = {"base_radius": (0.2, 1.5), "platform_radius": (0.1, 1.0), "half_pair_angle_deg": (2.0, 28.0),
              "home_height": (0.3, 1.5), "stroke_min": (0.1, 2.0), "stroke_max": (0.2, 3.0),
              "platform_mass": (0.1, 500.0), "housing_mass": (0.1, 100.0), "rod_mass": (0.1, 100.0),
              "force_min": (-1e6, -1.0), "force_max": (1.0, 1e6)}

    @classmethod
    def from_parameters(cls, values: dict) -> "StewartDesign":
        """A design from study parameters (names of ``RANGES``); unknown or out-of-range values refused."""
        base = cls()
        for name, value in values.items():
            if name not in cls.RANGES:
                raise ValueError(f"unknown Stewart design parameter {name!r} (accepted: {', '.join(cls.RANGES)})")
            low, high = cls.RANGES[name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
                raise ValueError(f"Stewart design parameter {name} {value!r} must be a number in [{low:g}, {high:g}]")
        v = {k: float(x) for k, x in values.items()}
        stroke = (v.get("stroke_min", base.stroke[0]), v.get("stroke_max", base.stroke[1]))
        if not stroke[0] < stroke[1]:
            raise ValueError("Stewart design: stroke_min must be below stroke_max")
        return cls(base_radius=v.get("base_radius", base.base_radius),
                   platform_radius=v.get("platform_radius", base.platform_radius),
                   half_pair_angle_deg=v.get("half_pair_angle_deg", base.half_pair_angle_deg),
                   home_height=v.get("home_height", base.home_height), stroke=stroke,
                   force_range=(v.get("force_min", base.force_range[0]), v.get("force_max", base.force_range[1])),
                   housing=base.housing | ({"mass": v["housing_mass"]} if "housing_mass" in v else {}),
                   rod=base.rod | ({"mass": v["rod_mass"]} if "rod_mass" in v else {}),
                   platform=base.platform | ({"mass": v["platform_mass"]} if "platform_mass" in v else {}))


def base_points(d: "StewartDesign") -> np.ndarray:
    angles = []
    for k in range(3):
        centre = 120.0 * k
        angles += [centre - d.half_pair_angle_deg, centre + d.half_pair_angle_deg]
    a = np.radians(angles)
    return np.stack([d.base_radius * np.cos(a), d.base_radius * np.sin(a), np.zeros(6)], axis=1)


def platform_points(d: "StewartDesign") -> np.ndarray:
    """Platform joints in the platform frame; leg i joins base point i to platform point i."""
    angles = []
    for k in range(3):
        # The leg from base angle 120k - 15 goes to the pair centred at 120k - 60, the other to 120k + 60.
        angles += [120.0 * k - 60.0 + d.half_pair_angle_deg, 120.0 * k + 60.0 - d.half_pair_angle_deg]
    a = np.radians(angles)
    return np.stack([d.platform_radius * np.cos(a), d.platform_radius * np.sin(a), np.zeros(6)], axis=1)


def frame_with_z(direction: np.ndarray) -> np.ndarray:
    """A rotation whose z axis is ``direction`` and whose x axis is horizontal."""
    z = direction / np.linalg.norm(direction)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


def rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix."""
    pitch = math.asin(-max(-1.0, min(1.0, rotation[2, 0])))
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return roll, pitch, yaw


def cylinder_inertia(mass: float, radius: float, length: float) -> tuple[float, float]:
    """(transverse, axial) moments of inertia of a solid cylinder about its COM (kg m²)."""
    return mass * (3 * radius**2 + length**2) / 12.0, mass * radius**2 / 2.0


def fmt(values) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def generate_urdf(d: "StewartDesign" = None) -> str:
    """The design's closed-chain URDF (pmsing's <pmsing> block included)."""
    d = d or StewartDesign()
    base, platform = base_points(d), platform_points(d)
    home_platform = platform + np.array([0.0, 0.0, d.home_height])
    lines = [
        '<?xml version="1.0"?>',
        "<!-- Generated by robots/generate_stewart.py; edit the script, not this file. -->",
        '<robot name="stewart_platform">',
        '  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>',
        '  <material name="housing"><color rgba="0.25 0.35 0.6 1"/></material>',
        '  <material name="rod"><color rgba="0.82 0.82 0.85 1"/></material>',
        '  <material name="platform"><color rgba="0.85 0.45 0.2 1"/></material>',
        '  <link name="world"/>',
        '  <link name="base_plate">',
        "    <visual>",
        '      <origin xyz="0 0 -0.02"/>',
        f'      <geometry><cylinder radius="{d.base_radius + 0.06}" length="0.04"/></geometry>',
        '      <material name="base_grey"/>',
        "    </visual>",
        "  </link>",
        '  <joint name="base_fixed" type="fixed"><parent link="world"/><child link="base_plate"/></joint>',
    ]
    pm, pr, pt = d.platform["mass"], d.platform["radius"], d.platform["thickness"]
    ixx = pm * (3 * pr**2 + pt**2) / 12.0
    izz = pm * pr**2 / 2.0
    lines += [
        '  <link name="platform">',
        "    <inertial>",
        '      <origin xyz="0 0 0"/>',
        f'      <mass value="{pm}"/>',
        f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{ixx:.6g}" iyz="0" izz="{izz:.6g}"/>',
        "    </inertial>",
        "    <visual>",
        f'      <geometry><cylinder radius="{pr}" length="{pt}"/></geometry>',
        '      <material name="platform"/>',
        "    </visual>",
        "  </link>",
        '  <joint name="platform_floating" type="floating">',
        '    <parent link="world"/><child link="platform"/>',
        f'    <origin xyz="0 0 {d.home_height}"/>',
        "  </joint>",
    ]
    closures, actuators, seeds = [], [], []
    t_h, a_h = cylinder_inertia(d.housing["mass"], d.housing["radius"], d.housing["length"])
    t_r, a_r = cylinder_inertia(d.rod["mass"], d.rod["radius"], d.rod["length"])
    for i in range(6):
        leg = f"leg{i + 1}"
        direction = home_platform[i] - base[i]
        length = float(np.linalg.norm(direction))
        roll, pitch, yaw = rpy(frame_with_z(direction))
        lines += [
            f'  <link name="{leg}_cross"/>',
            f'  <link name="{leg}_housing">',
            "    <inertial>",
            f'      <origin xyz="0 0 {d.housing["com"]}"/>',
            f'      <mass value="{d.housing["mass"]}"/>',
            f'      <inertia ixx="{t_h:.6g}" ixy="0" ixz="0" iyy="{t_h:.6g}" iyz="0" izz="{a_h:.6g}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="0 0 {d.housing["length"] / 2}"/>',
            f'      <geometry><cylinder radius="{d.housing["radius"]}" length="{d.housing["length"]}"/></geometry>',
            '      <material name="housing"/>',
            "    </visual>",
            "  </link>",
            f'  <link name="{leg}_rod">',
            "    <inertial>",
            f'      <origin xyz="0 0 {-d.rod["com"]}"/>',
            f'      <mass value="{d.rod["mass"]}"/>',
            f'      <inertia ixx="{t_r:.6g}" ixy="0" ixz="0" iyy="{t_r:.6g}" iyz="0" izz="{a_r:.6g}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="0 0 {-d.rod["length"] / 2}"/>',
            f'      <geometry><cylinder radius="{d.rod["radius"]}" length="{d.rod["length"]}"/></geometry>',
            '      <material name="rod"/>',
            "    </visual>",
            "  </link>",
            # Universal joint: the cross turns about the base frame's x axis, the housing about the cross's y.
            f'  <joint name="{leg}_u1" type="revolute">',
            f'    <parent link="base_plate"/><child link="{leg}_cross"/>',
            f'    <origin xyz="{fmt(base[i])}" rpy="{fmt((roll, pitch, yaw))}"/>',
            '    <axis xyz="1 0 0"/>',
            '    <limit lower="-1.2" upper="1.2" effort="0" velocity="10"/>',
            f'    <dynamics damping="{d.joint_damping["revolute"]}"/>',
            "  </joint>",
            f'  <joint name="{leg}_u2" type="revolute">',
            f'    <parent link="{leg}_cross"/><child link="{leg}_housing"/>',
            '    <axis xyz="0 1 0"/>',
            '    <limit lower="-1.2" upper="1.2" effort="0" velocity="10"/>',
            f'    <dynamics damping="{d.joint_damping["revolute"]}"/>',
            "  </joint>",
            f'  <joint name="{leg}_slide" type="prismatic">',
            f'    <parent link="{leg}_housing"/><child link="{leg}_rod"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{d.stroke[0]}" upper="{d.stroke[1]}" effort="{max(abs(f) for f in d.force_range)}" velocity="1"/>',
            f'    <dynamics damping="{d.joint_damping["prismatic"]}"/>',
            "  </joint>",
            f'  <link name="platform_joint{i + 1}"/>',
            f'  <joint name="platform_joint{i + 1}_fixed" type="fixed">',
            f'    <parent link="platform"/><child link="platform_joint{i + 1}"/>',
            f'    <origin xyz="{fmt(platform[i])}"/>',
            "  </joint>",
        ]
        closures.append(
            f'    <closure name="{leg}_spherical" type="point" link_a="{leg}_rod" link_b="platform_joint{i + 1}"/>'
        )
        actuators.append(f'    <actuator joint="{leg}_slide" min="{d.force_range[0]}" max="{d.force_range[1]}"/>')
        seeds.append(f'      <seed joint="{leg}_slide" position="{length:.10g}"/>')
    lines += [
        "  <!-- Closed-chain declarations; standard URDF parsers ignore this element. -->",
        '  <pmsing version="1">',
        '    <task frame="platform" type="se3"/>',
        '    <gravity xyz="0 0 -9.81"/>',
        *closures,
        *actuators,
        f'    <home x="0 0 {d.home_height} 0 0 0 1">',
        *seeds,
        "    </home>",
        "  </pmsing>",
        "</robot>",
    ]
    return "\n".join(lines) + "\n"


def quaternion_wxyz(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """MJCF's quat (w, x, y, z) of a rotation matrix (Shepperd's method, w ≥ 0)."""
    w = math.sqrt(max(0.0, 1.0 + np.trace(rotation))) / 2.0
    if w > 1e-6:
        x = (rotation[2, 1] - rotation[1, 2]) / (4 * w)
        y = (rotation[0, 2] - rotation[2, 0]) / (4 * w)
        z = (rotation[1, 0] - rotation[0, 1]) / (4 * w)
        return w, x, y, z
    k = int(np.argmax(np.diag(rotation)))
    raise ValueError(f"rotation too close to a half turn about axis {k} for this simple conversion")


def generate_mjcf(d: "StewartDesign" = None) -> str:
    d = d or StewartDesign()
    """The same platform in MJCF: the legs as bodies with two hinges (the universal joint, its cross a
    1e-9 kg body, as Pinocchio needs an inertia) and a slide whose ``ref`` is the home leg length, so
    qpos0 is the home pose and the slide coordinate is the leg length as in the URDF; the platform a
    free body held by six ``connect`` equalities (the spherical joints); motors with the force range
    as ``ctrlrange``."""
    base, platform = base_points(d), platform_points(d)
    home_platform = platform + np.array([0.0, 0.0, d.home_height])
    t_h, a_h = cylinder_inertia(d.housing["mass"], d.housing["radius"], d.housing["length"])
    t_r, a_r = cylinder_inertia(d.rod["mass"], d.rod["radius"], d.rod["length"])
    pm, pr, pt = d.platform["mass"], d.platform["radius"], d.platform["thickness"]
    ixx, izz = pm * (3 * pr**2 + pt**2) / 12.0, pm * pr**2 / 2.0
    lines = [
        "<!-- Generated by robots/generate_stewart.py (the MJCF twin of stewart_platform.urdf); edit the",
        "     script, not this file. pmsing needs the task: - -task platform:se3 -->",
        '<mujoco model="stewart_platform">',
        '  <compiler angle="radian"/>',
        '  <option gravity="0 0 -9.81" timestep="0.0005" integrator="RK4"/>',
        '  <default><geom contype="0" conaffinity="0"/></default>',
        "  <worldbody>",
        f'    <geom type="cylinder" pos="0 0 -0.02" size="{d.base_radius + 0.06} 0.02" rgba="0.35 0.35 0.38 1"/>',
    ]
    equalities, motors = [], []
    for i in range(6):
        leg = f"leg{i + 1}"
        direction = home_platform[i] - base[i]
        length = float(np.linalg.norm(direction))
        quat = quaternion_wxyz(frame_with_z(direction))
        lines += [
            f'    <body name="{leg}_cross" pos="{fmt(base[i])}" quat="{fmt(quat)}">',
            f'      <joint name="{leg}_u1" type="hinge" axis="1 0 0" limited="true" range="-1.2 1.2"/>',
            '      <inertial pos="0 0 0" mass="1e-9" diaginertia="1e-12 1e-12 1e-12"/>',
            f'      <body name="{leg}_housing">',
            f'        <joint name="{leg}_u2" type="hinge" axis="0 1 0" limited="true" range="-1.2 1.2"/>',
            f'        <inertial pos="0 0 {d.housing["com"]}" mass="{d.housing["mass"]}" diaginertia="{t_h:.6g} {t_h:.6g} {a_h:.6g}"/>',
            f'        <geom type="cylinder" fromto="0 0 0 0 0 {d.housing["length"]}" size="{d.housing["radius"]}" rgba="0.25 0.35 0.6 1"/>',
            f'        <body name="{leg}_rod" pos="0 0 {length:.10g}">',
            f'          <joint name="{leg}_slide" type="slide" axis="0 0 1" ref="{length:.10g}" limited="true" '
            f'range="{d.stroke[0]} {d.stroke[1]}"/>',
            f'          <inertial pos="0 0 {-d.rod["com"]}" mass="{d.rod["mass"]}" diaginertia="{t_r:.6g} {t_r:.6g} {a_r:.6g}"/>',
            f'          <geom type="cylinder" fromto="0 0 {-d.rod["length"]} 0 0 0" size="{d.rod["radius"]}" rgba="0.82 0.82 0.85 1"/>',
            "        </body>",
            "      </body>",
            "    </body>",
        ]
        equalities.append(f'    <connect name="{leg}_spherical" body1="{leg}_rod" body2="platform" anchor="0 0 0"/>')
        motors.append(f'    <motor name="{leg}_motor" joint="{leg}_slide" gear="1" ctrllimited="true" '
                      f'ctrlrange="{d.force_range[0]} {d.force_range[1]}"/>')
    lines += [
        f'    <body name="platform" pos="0 0 {d.home_height}">',
        "      <freejoint/>",
        f'      <inertial pos="0 0 0" mass="{pm}" diaginertia="{ixx:.6g} {ixx:.6g} {izz:.6g}"/>',
        f'      <geom type="cylinder" size="{pr} {pt / 2}" rgba="0.85 0.45 0.2 1"/>',
        "    </body>",
        "  </worldbody>",
        "  <equality>", *equalities, "  </equality>",
        "  <actuator>", *motors, "  </actuator>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"


