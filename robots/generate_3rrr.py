#!/usr/bin/env python3
"""Generate ``robots/planar_3rrr.urdf``: a planar 3-RRR parallel robot with an se2 task (x, y, θ).

Design (SI units), in the horizontal x-y plane (gravity −z, across the plane):
* actuated base revolutes on a circle of radius 0.50 m at 90°, 210°, 330°;
* proximal links 0.30 m (1.0 kg), distal links 0.30 m (0.8 kg), passive revolutes at the elbows and at
  the platform;
* a triangular platform (2.0 kg, joints on a circle of radius 0.15 m at the same angles, turned by θ);
* motors [−20, 20] N·m.

Tree: leg 1 carries the platform through its platform revolute; legs 2 and 3 end at their distal tips,
which two point closures pin to the platform's joints (the plane makes each point closure's z row
redundant: 7 tree DOF − 4 independent rows = 3).

Type-II (force) singularity: the three distal links' lines meet in one point. With the platform
centred at the origin this happens when every distal link is radial: C_i = 0.45 u(α_i + θ) with
|C_i − B_i| = 0.30, i.e. cos θ* = (0.45² + 0.50² − 0.30²)/(2·0.45·0.50), θ* = 0.634 rad (36.3°).
Path through it: robots/paths/planar_3rrr_rotation.yaml (θ from 0.30 to 1.00 rad at the centre).

Working mode: every elbow on the same side (clockwise of B_i → P_i); home x = (0, 0, 0.30).
Run ``python robots/generate_3rrr.py`` to rewrite the file.
"""

from __future__ import annotations

import math
import os

import numpy as np

BASE_RADIUS, PLATFORM_RADIUS = 0.50, 0.15
PROXIMAL, DISTAL = 0.30, 0.30
ANGLES = np.deg2rad([90.0, 210.0, 330.0])
MASSES = {"proximal": 1.0, "distal": 0.8, "platform": 2.0}
FORCE = 20.0
HOME = np.array([0.0, 0.0, 0.30])
ELBOW_SIGN = -1.0  # elbow clockwise of the base-to-platform-joint line


def singular_angle() -> float:
    reach = PLATFORM_RADIUS + DISTAL
    return math.acos((reach ** 2 + BASE_RADIUS ** 2 - PROXIMAL ** 2) / (2 * reach * BASE_RADIUS))


def unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def leg_angles(x: np.ndarray) -> list[tuple[float, float, float]]:
    """(base angle, elbow angle, platform-joint angle) of each leg at pose x, as joint positions
    relative to the joint frames below (zero: the link along the previous one)."""
    out = []
    for alpha in ANGLES:
        B = BASE_RADIUS * unit(alpha)
        P = x[:2] + PLATFORM_RADIUS * unit(alpha + x[2])
        v = P - B
        r = float(np.linalg.norm(v))
        gamma = math.acos((PROXIMAL ** 2 + r ** 2 - DISTAL ** 2) / (2 * PROXIMAL * r))
        phi = math.atan2(v[1], v[0]) + ELBOW_SIGN * gamma  # proximal link direction
        C = B + PROXIMAL * unit(phi)
        psi = math.atan2(*(P - C)[::-1])  # distal link direction
        out.append((phi, psi - phi, (alpha + x[2]) - psi))
    return out


def inertial(mass: float, length: float) -> str:
    izz = mass * length ** 2 / 12.0
    return (f'<inertial><origin xyz="{length / 2:.6f} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="1e-4" ixy="0" ixz="0" iyy="{izz:.8f}" iyz="0" izz="{izz:.8f}"/></inertial>')


def link_visual(length: float, radius: float, colour: str) -> str:
    return (f'<visual><origin xyz="{length / 2:.6f} 0 0" rpy="0 1.5707963267948966 0"/>'
            f'<geometry><cylinder radius="{radius}" length="{length}"/></geometry>'
            f'<material name="{colour}"><color rgba="{colour_rgba(colour)}"/></material></visual>')


def colour_rgba(name: str) -> str:
    return {"proximal": "0.25 0.35 0.6 1", "distal": "0.8 0.8 0.82 1", "platform": "0.85 0.45 0.2 1",
            "base": "0.3 0.3 0.32 1"}[name]


def urdf() -> str:
    seeds = leg_angles(HOME)
    lines = ['<?xml version="1.0"?>', "<!-- " + __doc__.split("Run ``")[0].strip().replace("--", "-") + " -->",
             '<robot name="planar_3rrr">', '  <link name="world">']
    for alpha in ANGLES:
        B = BASE_RADIUS * unit(alpha)
        lines.append(f'    <visual><origin xyz="{B[0]:.6f} {B[1]:.6f} -0.02"/><geometry><cylinder radius="0.04" '
                     f'length="0.02"/></geometry><material name="base"><color rgba="{colour_rgba("base")}"/></material></visual>')
    lines.append("  </link>")
    for i in range(3):
        n = i + 1
        lines.append(f'  <link name="proximal{n}">{inertial(MASSES["proximal"], PROXIMAL)}'
                     f'{link_visual(PROXIMAL, 0.018, "proximal")}</link>')
        lines.append(f'  <link name="distal{n}">{inertial(MASSES["distal"], DISTAL)}'
                     f'{link_visual(DISTAL, 0.012, "distal")}</link>')
        if n > 1:
            lines.append(f'  <link name="distal{n}_tip"/>')
    platform_izz = 0.5 * MASSES["platform"] * PLATFORM_RADIUS ** 2
    # The platform link's frame is at leg 1's platform joint (see below): its centre is at (−r_p, 0).
    lines.append(f'  <link name="platform"><inertial><origin xyz="{-PLATFORM_RADIUS} 0 0"/>'
                 f'<mass value="{MASSES["platform"]}"/>'
                 f'<inertia ixx="{platform_izz / 2:.8f}" ixy="0" ixz="0" iyy="{platform_izz / 2:.8f}" iyz="0" '
                 f'izz="{platform_izz:.8f}"/></inertial>'
                 f'<visual><origin xyz="{-PLATFORM_RADIUS} 0 0"/><geometry><cylinder radius="{PLATFORM_RADIUS + 0.02}" '
                 f'length="0.02"/></geometry>'
                 f'<material name="platform"><color rgba="{colour_rgba("platform")}"/></material></visual></link>')
    for k in (1, 2):
        lines.append(f'  <link name="platform_joint{k + 1}"/>')
    for i, alpha in enumerate(ANGLES):
        n = i + 1
        B = BASE_RADIUS * unit(alpha)
        lines.append(f'  <joint name="a{n}" type="revolute"><parent link="world"/><child link="proximal{n}"/>'
                     f'<origin xyz="{B[0]:.9f} {B[1]:.9f} 0"/><axis xyz="0 0 1"/>'
                     f'<limit lower="-6.3" upper="6.3" effort="{FORCE}" velocity="20"/></joint>')
        lines.append(f'  <joint name="e{n}" type="revolute"><parent link="proximal{n}"/><child link="distal{n}"/>'
                     f'<origin xyz="{PROXIMAL} 0 0"/><axis xyz="0 0 1"/>'
                     f'<limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>')
        if n == 1:
            lines.append(f'  <joint name="p1" type="revolute"><parent link="distal1"/><child link="platform"/>'
                         f'<origin xyz="{DISTAL} 0 0"/><axis xyz="0 0 1"/>'
                         f'<limit lower="-6.3" upper="6.3" effort="0" velocity="20"/></joint>')
        else:
            lines.append(f'  <joint name="distal{n}_end" type="fixed"><parent link="distal{n}"/>'
                         f'<child link="distal{n}_tip"/><origin xyz="{DISTAL} 0 0"/></joint>')
    # The platform link's frame: origin at leg 1's platform joint P1, x axis pointing from the centre to
    # P1 (the seeds' platform-joint angle puts it along α1 + θ). In it the centre is (−r_p, 0) and
    # joint k is the centre + r_p u(α_k − α1); the task frame at the centre is turned by −α1, so its
    # angle in the world is θ.
    for k in (1, 2):
        local = np.array([-PLATFORM_RADIUS, 0.0]) + PLATFORM_RADIUS * unit(ANGLES[k] - ANGLES[0])
        lines.append(f'  <joint name="platform_joint{k + 1}_mount" type="fixed"><parent link="platform"/>'
                     f'<child link="platform_joint{k + 1}"/><origin xyz="{local[0]:.12f} {local[1]:.12f} 0"/></joint>')
    lines.append('  <link name="platform_centre"/>')
    lines.append(f'  <joint name="platform_centre_mount" type="fixed"><parent link="platform"/>'
                 f'<child link="platform_centre"/><origin xyz="{-PLATFORM_RADIUS} 0 0" rpy="0 0 {-ANGLES[0]:.15f}"/></joint>')
    lines.append('  <pmsing version="1">')
    lines.append('    <task frame="platform_centre" type="se2"/>')
    lines.append('    <gravity xyz="0 0 -9.81"/>')
    for k in (2, 3):
        lines.append(f'    <closure name="platform_joint{k}" type="point" link_a="platform_joint{k}" '
                     f'link_b="distal{k}_tip"/>')
    for n in (1, 2, 3):
        lines.append(f'    <actuator joint="a{n}" min="{-FORCE}" max="{FORCE}"/>')
    lines.append(f'    <home x="{HOME[0]} {HOME[1]} {HOME[2]}">')
    for n, (phi_n, elbow_n, platform_n) in enumerate(seeds, start=1):
        lines.append(f'      <seed joint="a{n}" position="{phi_n:.9f}"/>')
        lines.append(f'      <seed joint="e{n}" position="{elbow_n:.9f}"/>')
        if n == 1:
            lines.append(f'      <seed joint="p1" position="{platform_n:.9f}"/>')
    lines.append("    </home>")
    lines.append("  </pmsing>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def sdf() -> str:
    """The same robot as an SDF model: link poses at the home pose (the model's reference
    configuration), so joint coordinates are offsets from home; legs 2 and 3 meet the platform through
    revolute loop joints, which pmsing reads as revolute closures."""
    seeds = leg_angles(HOME)
    lines = ['<?xml version="1.0"?>',
             "<!-- Generated by robots/generate_3rrr.py: the planar 3-RRR of planar_3rrr.urdf as SDF. pmsing",
             "     needs the task: - -task platform:se2. Joint coordinates are offsets from the home pose. -->",
             '<sdf version="1.7">', '  <model name="planar_3rrr">',
             '    <link name="base"><pose>0 0 0 0 0 0</pose></link>',
             '    <joint name="base_fixed" type="fixed"><parent>world</parent><child>base</child></joint>']

    def inertial_block(mass, length):
        izz = mass * length ** 2 / 12.0
        return (f"<inertial><mass>{mass}</mass><pose>{length / 2:.12f} 0 0 0 0 0</pose><inertia><ixx>1e-4</ixx>"
                f"<iyy>{izz:.8f}</iyy><izz>{izz:.8f}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>")

    def revolute(name, parent, child, effort):
        return (f'    <joint name="{name}" type="revolute"><parent>{parent}</parent><child>{child}</child>'
                f'<pose>0 0 0 0 0 0</pose><axis><xyz>0 0 1</xyz><limit><lower>-6.3</lower><upper>6.3</upper>'
                f'<effort>{effort}</effort></limit></axis></joint>')

    for i, alpha in enumerate(ANGLES):
        n = i + 1
        B = BASE_RADIUS * unit(alpha)
        phi, elbow, _ = seeds[i]
        C = B + PROXIMAL * unit(phi)
        lines.append(f'    <link name="proximal{n}"><pose>{B[0]:.12f} {B[1]:.12f} 0 0 0 {phi:.12f}</pose>'
                     f'{inertial_block(MASSES["proximal"], PROXIMAL)}</link>')
        lines.append(f'    <link name="distal{n}"><pose>{C[0]:.12f} {C[1]:.12f} 0 0 0 {phi + elbow:.12f}</pose>'
                     f'{inertial_block(MASSES["distal"], DISTAL)}</link>')
    izz = 0.5 * MASSES["platform"] * PLATFORM_RADIUS ** 2
    lines.append(f'    <link name="platform"><pose>{HOME[0]} {HOME[1]} 0 0 0 {HOME[2]}</pose><inertial>'
                 f'<mass>{MASSES["platform"]}</mass><inertia><ixx>{izz / 2:.8f}</ixx><iyy>{izz / 2:.8f}</iyy>'
                 f'<izz>{izz:.8f}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial></link>')
    for i in range(3):
        n = i + 1
        lines.append(revolute(f"a{n}", "base", f"proximal{n}", FORCE))
        lines.append(revolute(f"e{n}", f"proximal{n}", f"distal{n}", 0))
    for i, alpha in enumerate(ANGLES):
        n = i + 1
        P = PLATFORM_RADIUS * unit(alpha)  # in the platform frame
        lines.append(f'    <joint name="p{n}" type="revolute"><parent>distal{n}</parent><child>platform</child>'
                     f'<pose>{P[0]:.12f} {P[1]:.12f} 0 0 0 0</pose><axis><xyz>0 0 1</xyz></axis></joint>')
    lines += ["  </model>", "</sdf>"]
    return "\n".join(lines) + "\n"


def main() -> None:
    folder = os.path.dirname(os.path.abspath(__file__))
    for name, text in (("planar_3rrr.urdf", urdf()), ("planar_3rrr.sdf", sdf())):
        target = os.path.join(folder, name)
        with open(target, "w", encoding="utf-8") as stream:
            stream.write(text)
        print(f"wrote {target}")
    print(f"singular angle θ* = {singular_angle():.6f} rad at the centre")


if __name__ == "__main__":
    main()
