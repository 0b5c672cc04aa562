#!/usr/bin/env python3
"""Generate ``robots/stewart_platform.urdf``: a 6-UPS Gough–Stewart platform as a closed-chain URDF.

Design (SI units): semi-regular hexagons — base joints on a circle of radius 0.50 m in pairs centred at
0°, 120°, 240° (±15°), platform joints on a circle of radius 0.30 m in pairs centred at 60°, 180°, 300°
(∓15°); home height 0.70 m (platform joint plane above the base joint plane).
Each leg: universal joint at the base (two revolute joints through a massless cross), an electric
cylinder housing (4 kg, COM 0.20 m above the U joint), an active prismatic joint whose position is the
leg length (U centre to S centre, stroke 0.55 m … 1.15 m), a piston rod (2 kg, COM 0.25 m below the
S joint), and a spherical joint at the platform, which is the 3-D point closure itself.
Platform: 25 kg disk (radius 0.32 m, 0.04 m thick) carried in the tree by a floating joint whose
origin is the home pose, so the neutral configuration is the home pose.
Actuator forces: [−3000, 4000] N (pull weaker than push, as in a ball-screw cylinder).

The design lives in ``pmsing/model/generators/stewart.py`` (parametric, used by studies); run
``python robots/generate_stewart.py`` to rewrite the two files for the default design.
"""

from __future__ import annotations

import os

from pmsing.model.generators.stewart import StewartDesign, generate_mjcf as _generate_mjcf, generate_urdf


def generate() -> str:
    """``robots/stewart_platform.urdf``: the default design."""
    return generate_urdf(StewartDesign())


def generate_mjcf() -> str:
    """``robots/stewart_platform.xml``: the default design in MJCF."""
    return _generate_mjcf(StewartDesign())


if __name__ == "__main__":
    folder = os.path.dirname(os.path.abspath(__file__))
    for name, text in (("stewart_platform.urdf", generate()), ("stewart_platform.xml", generate_mjcf())):
        target = os.path.join(folder, name)
        with open(target, "w", encoding="utf-8") as stream:
            stream.write(text)
        print(f"wrote {target}")
