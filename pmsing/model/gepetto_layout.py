"""Robots in the layout of the Gepetto ``example-parallel-robots`` collection: a directory with a URDF
tree (``robot.urdf``) and a ``robot.yaml`` sidecar naming the loops and the motors.

``robot.yaml`` keys read by pmsing:

* ``closed_loop``: pairs ``[frame_a, frame_b]`` of URDF link or joint names whose frames coincide;
* ``type``: per pair, ``3d`` (the origins coincide: a point closure) or ``6d`` (the frames coincide);
* ``name_mot``: the actuated joints (exact joint names).

Other keys of the collection (``name_spherical``, ...) describe the tree, which the URDF already
states, and are ignored. The collection gives no actuator limits: they default to each motor
joint's URDF ``<limit effort>`` as [−effort, effort] — said in a notice — unless set with
``--actuator NAME=MIN:MAX``. Gravity is −9.81 m/s² along z; the task frame comes from ``--task``.
The URDF is read with every check of pmsing's own robot files (size, structure, physics, confined
meshes).
"""

from __future__ import annotations

import os
from typing import Sequence

from ..files import read_text_bounded
from ..yaml_input import load_yaml
from .exceptions import RobotFileFormatError, RobotFileNotFoundError
from .robot_file import (
    ActuatorDeclaration,
    ClosureDeclaration,
    RobotDeclarations,
    RobotFile,
    parse_actuator_spec,
    parse_robot_text,
    read_urdf_text,
    required_task,
)
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits

SIDECAR = "robot.yaml"
TREE = "robot.urdf"
#: Largest sidecar accepted (bytes) and most loops.
MAX_SIDECAR_BYTES = 1 << 16
MAX_LOOPS = 256
LOOP_TYPES = {"3d": "point", "6d": "frame"}
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


def is_gepetto_layout(path: str) -> bool:
    """A directory holding robot.yaml, or a file named robot.yaml."""
    return (os.path.isdir(path) and os.path.isfile(os.path.join(path, SIDECAR))) or \
        (os.path.basename(path) == SIDECAR)


def _names(value, key: str, where: str) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and 0 < len(v) <= 200 for v in value):
        raise RobotFileFormatError(f"{where}: {key} must be a list of names")
    return value


def load_gepetto_layout(path: str | os.PathLike[str], task=None, actuators: Sequence = (),
                        limits: ResourceLimits = DEFAULT_LIMITS) -> RobotFile:
    """Read a Gepetto-layout robot: the directory or its ``robot.yaml`` (see the module docstring)."""
    path = os.fspath(path)
    folder = path if os.path.isdir(path) else os.path.dirname(os.path.abspath(path))
    sidecar = os.path.join(folder, SIDECAR)
    where = sidecar
    text = read_text_bounded(sidecar, MAX_SIDECAR_BYTES, "robot.yaml", RobotFileNotFoundError, RobotFileFormatError)
    document = load_yaml(text, where, RobotFileFormatError)
    if not isinstance(document, dict):
        raise RobotFileFormatError(f"{where}: expected a mapping with closed_loop, type and name_mot")
    pairs = document.get("closed_loop", [])
    if not isinstance(pairs, list) or len(pairs) > MAX_LOOPS or not all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(n, str) for n in p) for p in pairs):
        raise RobotFileFormatError(f"{where}: closed_loop must be a list of [frame_a, frame_b] pairs")
    kinds = _names(document.get("type", []), "type", where)
    if len(kinds) != len(pairs):
        raise RobotFileFormatError(f"{where}: {len(pairs)} closed_loop pairs but {len(kinds)} types")
    motors = _names(document.get("name_mot", []), "name_mot", where)
    urdf = os.path.join(folder, TREE)
    tree_text = read_urdf_text(urdf, limits)
    root, tree_text = parse_robot_text(tree_text, urdf, limits)

    # The collection names links or joints (Pinocchio gives every joint a frame of its name).
    links = {link.get("name") for link in root.findall("link")} | {j.get("name") for j in root.findall("joint")}
    closures = []
    for k, ((frame_a, frame_b), kind) in enumerate(zip(pairs, kinds)):
        closure_type = LOOP_TYPES.get(kind.lower())
        if closure_type is None:
            raise RobotFileFormatError(f"{where}: loop #{k + 1} has type {kind!r}, not 3d or 6d")
        for name in (frame_a, frame_b):
            if name not in links:
                raise RobotFileFormatError(f"{where}: loop #{k + 1} names {name!r}, which is no link or joint of {TREE}")
        closures.append(ClosureDeclaration(name=f"loop_{k + 1}", type=closure_type, link_a=frame_a, link_b=frame_b))

    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    overrides = {a.joint: a for a in (a if isinstance(a, ActuatorDeclaration) else parse_actuator_spec(a)
                                      for a in actuators)}
    declared, notices = [], []
    for motor in motors + [j for j in overrides if j not in motors]:
        if motor not in joints:
            raise RobotFileFormatError(f"{where}: motor {motor!r} is no joint of {TREE}")
        if motor in overrides:
            declared.append(overrides[motor])
            continue
        limit = joints[motor].find("limit")
        try:
            effort = float(limit.get("effort", "0")) if limit is not None else 0.0
        except ValueError:
            effort = 0.0
        if not effort > 0:
            raise RobotFileFormatError(f"{where}: motor {motor!r} has no positive URDF effort limit; give "
                                       f"--actuator {motor}=MIN:MAX")
        declared.append(ActuatorDeclaration(joint=motor, force_min=-effort, force_max=effort))
        notices.append(f"{motor}: force limits [-{effort:g}, {effort:g}] from its URDF effort limit")
    if not declared:
        raise RobotFileFormatError(f"{where}: name_mot lists no motors; give --actuator NAME=MIN:MAX")
    declaration = required_task(task, where, "the layout")
    declarations = RobotDeclarations(task=declaration, closures=tuple(closures), actuators=tuple(declared),
                                     gravity=DEFAULT_GRAVITY, home_x=None, home_seed={})
    return RobotFile(path=urdf, urdf_text=tree_text, declarations=declarations, format="gepetto",
                     notices=tuple(notices))
