"""SDF (Gazebo) robot files as closed chains, read by pmsing itself (the Pinocchio build here has no
SDFormat support).

What is read, and how:

* ``<model>`` with ``<link name>`` (``<pose>`` x y z roll pitch yaw in the model frame; ``<inertial>``
  with ``<mass>``, ``<pose>`` of the centre of mass in the link frame and ``<inertia>`` about it) and
  ``<joint name type>`` (``revolute``, ``continuous``, ``prismatic``, ``fixed``, ``ball``;
  ``<parent>``, ``<child>``, ``<pose>`` in the child link's frame, ``<axis><xyz>`` in the joint frame —
  or the model frame with ``<use_parent_model_frame>`` / ``expressed_in="__model__"`` —, ``<limit>``
  with ``<lower>``, ``<upper>``, ``<effort>``). The link poses are the reference configuration, in
  which the loops are closed.
* The tree is a depth-first spanning tree from the base: the link a joint to ``world`` holds (or,
  without one, the first link, fixed, with a note). A joint whose child is already in the tree closes
  a loop: ``revolute``/``continuous`` → a revolute closure (the hinge's axis is the closure frames' z),
  ``ball`` → a point closure, ``fixed`` → a frame closure; a prismatic loop joint is refused.
* Actuators: the revolute and prismatic tree joints with a positive ``<effort>`` limit, as
  [−effort, effort] (said in a note), unless ``--actuator NAME=MIN:MAX`` names them. Gravity is
  −9.81 m/s² along z (SDF states it in the world, not the model); the task frame comes from ``--task``.

Untrusted like every input: bounded size and counts, defusedxml, no ``<include>``, poses only in the
model frame (``relative_to`` other than ``__model__`` is refused), finite numbers.
"""

from __future__ import annotations

import collections
import os
from typing import Sequence
from xml.etree.ElementTree import Element

import numpy as np

from .exceptions import RobotFileFormatError
from .robot_file import (
    ActuatorDeclaration,
    ClosureDeclaration,
    RobotDeclarations,
    declared_numbers,
    RobotFile,
    parse_actuator_spec,
    read_xml_root,
    required_task,
    xml_root_tag,
)
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits

TREE_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
LOOP_CLOSURES = {"revolute": "revolute", "continuous": "revolute", "ball": "point", "fixed": "frame"}
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


def is_sdf_text(text: str) -> bool:
    return xml_root_tag(text) == "sdf"


def _numbers(text, where: str, count: int) -> np.ndarray:
    """An SDF element's numbers (:func:`declared_numbers`, spaces only)."""
    return np.array(declared_numbers(text, count, where, commas=False))


def _pose(element: Element, where: str):
    """The ``<pose>`` child (x y z roll pitch yaw) as a pin.SE3; identity when absent."""
    import pinocchio as pin

    pose = element.find("pose")
    if pose is None or not (pose.text or "").strip():
        return pin.SE3.Identity()
    if pose.get("relative_to") not in (None, "", "__model__"):
        raise RobotFileFormatError(f"{where}: <pose relative_to={pose.get('relative_to')!r}> is not supported; give "
                                   "poses in the model frame")
    v = _numbers(pose.text, f"{where} <pose>", 6)
    return pin.SE3(pin.rpy.rpyToMatrix(*v[3:]), v[:3])


def _child_text(element: Element, tag: str, where: str) -> str:
    child = element.find(tag)
    if child is None or not (child.text or "").strip():
        raise RobotFileFormatError(f"{where}: <{tag}> is required")
    return child.text.strip()


def _inertia(link: Element, where: str):
    import pinocchio as pin

    inertial = link.find("inertial")
    if inertial is None:
        return pin.Inertia.Zero()
    mass = float(_numbers(_child_text(inertial, "mass", f"{where} <inertial>"), f"{where} <mass>", 1)[0])
    com = _pose(inertial, f"{where} <inertial>")
    tensor = np.zeros((3, 3))
    element = inertial.find("inertia")
    if element is not None:
        for (i, j), key in {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 1): "ixy", (0, 2): "ixz", (1, 2): "iyz"}.items():
            node = element.find(key)
            value = float(_numbers(node.text, f"{where} <{key}>", 1)[0]) if node is not None else 0.0
            tensor[i, j] = tensor[j, i] = value
    # About the centre of mass, in the frame of the <inertial> pose: rotate into the link frame.
    return pin.Inertia(mass, com.translation, com.rotation @ tensor @ com.rotation.T)


def _axis(joint: Element, joint_pose, where: str) -> np.ndarray:
    axis = joint.find("axis")
    if axis is None or axis.find("xyz") is None:
        raise RobotFileFormatError(f"{where}: <axis><xyz> is required")
    xyz = axis.find("xyz")
    vector = _numbers(xyz.text, f"{where} <axis><xyz>", 3)
    norm = float(np.linalg.norm(vector))
    if not norm > 1e-12:
        raise RobotFileFormatError(f"{where}: the axis is zero")
    vector = vector / norm
    in_model = (axis.findtext("use_parent_model_frame", "").strip() in ("true", "1")) or \
        xyz.get("expressed_in") == "__model__"
    return joint_pose.rotation.T @ vector if in_model else vector  # in the joint frame


def _frame_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation whose z column is ``axis``."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def load_sdf_file(path: str | os.PathLike[str], task=None, actuators: Sequence = (),
                  limits: ResourceLimits = DEFAULT_LIMITS) -> RobotFile:
    """Read an SDF model as a closed chain (see the module docstring)."""
    import pinocchio as pin

    from .pinocchio_source import check_model

    where = os.fspath(path)
    root = read_xml_root(where, limits, "SDF file", "sdf")
    if root.find(".//include") is not None:
        raise RobotFileFormatError(f"{where}: <include> is not supported (it reads other files)")
    models = root.findall("model") or [m for world in root.findall("world") for m in world.findall("model")]
    if len(models) != 1:
        raise RobotFileFormatError(f"{where}: expected exactly one <model>, found {len(models)}")
    sdf_model = models[0]
    links = {link.get("name"): link for link in sdf_model.findall("link")}
    joints = sdf_model.findall("joint")
    if None in links or len(links) != len(sdf_model.findall("link")):
        raise RobotFileFormatError(f"{where}: every <link> needs a unique name")
    if len(links) > limits.max_joints or len(joints) > limits.max_joints:
        raise RobotFileFormatError(f"{where}: {max(len(links), len(joints))} links or joints exceed the limit of "
                                   f"{limits.max_joints}")
    link_pose = {name: _pose(link, f"{where}: <link name={name!r}>") for name, link in links.items()}

    notices = []
    base = None
    by_parent = collections.defaultdict(list)
    for joint in joints:
        name = joint.get("name")
        place = f"{where}: <joint name={name!r}>"
        parent, child = _child_text(joint, "parent", place), _child_text(joint, "child", place)
        for link in (parent, child):
            if link != "world" and link not in links:
                raise RobotFileFormatError(f"{place}: names link {link!r}, which the model does not have")
        if parent == "world":
            if joint.get("type") != "fixed" or base is not None:
                raise RobotFileFormatError(f"{place}: the base must be one link fixed to the world")
            base = child
            continue
        by_parent[parent].append(joint)
    if base is None:
        base = sdf_model.find("link").get("name")
        notices.append(f"{base}: no joint to the world; taken as the fixed base")

    model = pin.Model()
    model.name = sdf_model.get("name", os.path.splitext(os.path.basename(where))[0])
    # For each link in the tree: (its joint id, the link frame relative to that joint's frame).
    placed = {base: (0, link_pose[base])}
    model.appendBodyToJoint(0, _inertia(links[base], f"{where}: <link name={base!r}>"), link_pose[base])
    model.addBodyFrame(base, 0, link_pose[base], 0)
    closures = []
    # Depth first: Pinocchio's algorithms (crba among them) need every subtree's velocity indices to
    # be contiguous, so a joint's whole subtree is added before its next sibling.
    def attach(link: str, depth: int) -> None:
        if depth > limits.max_depth:
            raise RobotFileFormatError(f"{where}: links nested deeper than {limits.max_depth}")
        for joint in by_parent[link]:  # each link is attached once, so each joint is seen once
            name = joint.get("name")
            parent, child = link, joint.findtext("child").strip()
            place = f"{where}: <joint name={name!r}>"
            kind = joint.get("type")
            joint_in_child = _pose(joint, place)  # the joint frame in the child link's frame
            joint_in_model = link_pose[child] * joint_in_child
            parent_joint, parent_link_in_joint = placed[parent]
            joint_in_parent_joint = parent_link_in_joint * link_pose[parent].inverse() * joint_in_model
            if child in placed:  # a loop-closing joint
                closure_type = LOOP_CLOSURES.get(kind)
                if closure_type is None:
                    raise RobotFileFormatError(f"{place}: a {kind} joint cannot close a loop in pmsing")
                turn = pin.SE3.Identity()
                if closure_type == "revolute":
                    turn = pin.SE3(_frame_with_z(_axis(joint, joint_in_model, place)), np.zeros(3))
                frame_child = joint_in_child * turn
                frame_parent = link_pose[parent].inverse() * joint_in_model * turn
                closures.append(ClosureDeclaration(
                    name=name, type=closure_type,
                    link_a=child, xyz_a=tuple(frame_child.translation), rpy_a=tuple(pin.rpy.matrixToRpy(frame_child.rotation)),
                    link_b=parent, xyz_b=tuple(frame_parent.translation),
                    rpy_b=tuple(pin.rpy.matrixToRpy(frame_parent.rotation))))
                continue
            inertia = _inertia(links[child], f"{where}: <link name={child!r}>")
            if kind == "fixed":
                child_in_joint = joint_in_parent_joint * joint_in_child.inverse()
                model.appendBodyToJoint(parent_joint, inertia, child_in_joint)
                model.addBodyFrame(child, parent_joint, child_in_joint, 0)
                placed[child] = (parent_joint, child_in_joint)
                attach(child, depth + 1)
                continue
            if kind not in ("revolute", "continuous", "prismatic"):
                raise RobotFileFormatError(f"{place}: joint type {kind!r} is not supported in the tree")
            axis = _axis(joint, joint_in_model, place)
            limit = joint.find("axis/limit")
            lower, upper = -np.inf, np.inf
            if kind != "continuous" and limit is not None and limit.find("lower") is not None:
                lower = float(_numbers(limit.findtext("lower"), f"{place} <lower>", 1)[0])
                upper = float(_numbers(limit.findtext("upper"), f"{place} <upper>", 1)[0])
            joint_model = pin.JointModelRevoluteUnaligned(*axis) if kind != "prismatic" else \
                pin.JointModelPrismaticUnaligned(*axis)
            joint_id = model.addJoint(parent_joint, joint_model, joint_in_parent_joint, name)
            idx = model.joints[joint_id].idx_q
            model.lowerPositionLimit[idx], model.upperPositionLimit[idx] = lower, upper
            effort = float(_numbers(limit.findtext("effort") or "0", f"{place} <effort>", 1)[0]) if limit is not None \
                else 0.0
            model.effortLimit[model.joints[joint_id].idx_v] = effort
            child_in_joint = joint_in_child.inverse()
            model.appendBodyToJoint(joint_id, inertia, child_in_joint)
            model.addBodyFrame(child, joint_id, child_in_joint, 0)
            placed[child] = (joint_id, child_in_joint)
            attach(child, depth + 1)

    attach(base, 0)
    unreached = sorted(set(links) - set(placed))
    if unreached:
        raise RobotFileFormatError(f"{where}: link {unreached[0]!r} is not connected to the base {base!r}")
    model.gravity.linear = np.array(DEFAULT_GRAVITY)
    check_model(model, where, limits)

    overrides = [a if isinstance(a, ActuatorDeclaration) else parse_actuator_spec(a) for a in actuators]
    if overrides:
        declared = overrides
    else:
        declared = []
        for j in range(1, model.njoints):
            effort = float(model.effortLimit[model.joints[j].idx_v])
            if effort > 0:
                declared.append(ActuatorDeclaration(joint=model.names[j], force_min=-effort, force_max=effort))
                notices.append(f"{model.names[j]}: actuated, force limits [-{effort:g}, {effort:g}] from its "
                               "SDF effort limit")
    if not declared:
        raise RobotFileFormatError(f"{where}: no joint has a positive <effort> limit; give --actuator NAME=MIN:MAX")
    declaration = required_task(task, where, "an SDF model")
    declarations = RobotDeclarations(task=declaration, closures=tuple(closures), actuators=tuple(declared),
                                     gravity=DEFAULT_GRAVITY, home_x=None, home_seed={})
    prepared = pin.Model(model)
    return RobotFile(path=where, urdf_text="", declarations=declarations, model_builder=lambda: pin.Model(prepared),
                     format="sdf", notices=tuple(notices))
