"""MJCF (MuJoCo) robot files as closed chains.

What pmsing reads from an MJCF file, and how:

* the kinematic tree and inertias — Pinocchio's MJCF reader (``buildModelAndConstraintsFromMJCF``),
  which infers a body's inertia from its geoms when it has no ``<inertial>``, as MuJoCo does. It builds
  only the first top-level body of ``<worldbody>``: pmsing first wraps several top-level bodies in one
  static root body (``pmsing_world``, no joint, no mass), which changes nothing physically;
* ``<equality><connect>`` → a point closure, ``<weld>`` → a frame closure (Pinocchio computes the
  second body's anchor at the reference configuration qpos0, MuJoCo's rule); other equality types
  (joint, tendon, distance) are refused;
* ``<actuator><motor joint=… gear=… ctrlrange=… forcerange=…>`` (and ``<general>`` with a fixed gain
  and no bias, which is a motor) → actuated joints with asymmetric limits: the joint force is
  gear × actuator force, the actuator force within ctrlrange (when limited) and forcerange (when
  limited); ``<default>`` classes are resolved. Servos (position, velocity, …) are refused — they are
  not force actuators. ``--actuator NAME=MIN:MAX`` sets or overrides a joint's limits;
* ``<option gravity>`` (default 0 0 −9.81; Pinocchio's reader ignores it);
* the task frame, which MJCF has no notion of: ``--task FRAME[:AXES]`` with a site or body name.

Untrusted as every input: the file is bounded in size, bodies and depth; XML through defusedxml (no
DTD, no entities); ``<include>`` is refused; mesh, texture and height-field files must be relative
paths inside the file's directory. The home configuration is qpos0 (joints at their ``ref``) with the
loops closed.
"""

from __future__ import annotations

import os
import tempfile
from typing import Callable, Optional, Sequence
from xml.etree.ElementTree import Element, tostring

import numpy as np

from .exceptions import RobotFileFormatError, UnknownJointError
from .robot_file import (
    ActuatorDeclaration,
    RobotFile,
    declared_numbers,
    read_xml_root,
    required_task,
    xml_root_tag,
)
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits, captured_stderr

#: MuJoCo's default gravity (m/s²).
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
#: Elements that would read other files or generate bodies pmsing cannot check.
REFUSED_ELEMENTS = ("include", "composite", "flexcomp", "replicate", "attach", "frame")
#: Equality constraints that are loop closures, and their pmsing closure types.
CLOSURE_EQUALITIES = {"connect": "point", "weld": "frame"}
FILE_ATTRIBUTES = {"mesh": "file", "hfield": "file", "texture": "file", "skin": "file"}
ROOT_BODY = "pmsing_world"


def is_mjcf_text(text: str) -> bool:
    """Whether a file's text looks like MJCF (its root element is <mujoco>)."""
    return xml_root_tag(text) == "mujoco"


def _floats(text: Optional[str], where: str, count: Optional[int] = None) -> Optional[np.ndarray]:
    """An MJCF attribute's numbers (:func:`declared_numbers`, spaces only), None when it is absent."""
    return None if text is None else np.array(declared_numbers(text, count, where, commas=False))


def _defaults(root: Element) -> dict[str, dict[str, dict[str, str]]]:
    """class → element tag → attributes, with nested classes inheriting from their parents."""
    classes: dict[str, dict[str, dict[str, str]]] = {}

    def walk(element: Element, name: str, inherited: dict[str, dict[str, str]]) -> None:
        own = {tag: dict(attrs) for tag, attrs in inherited.items()}
        for child in element:
            if child.tag != "default":
                own[child.tag] = {**own.get(child.tag, {}), **child.attrib}
        classes[name] = own
        for child in element:
            if child.tag == "default":
                walk(child, child.get("class", name), own)

    for top in root.findall("default"):
        walk(top, top.get("class", "main"), {})
    return classes


def _attributes(element: Element, classes: dict, default_class: str = "main") -> dict[str, str]:
    base = classes.get(element.get("class", default_class), classes.get("main", {})).get(element.tag, {})
    return {**base, **element.attrib}


def _limited(attrs: dict[str, str], key: str) -> bool:
    flag = attrs.get(f"{key}limited", "auto")
    if flag in ("true", "1"):
        return True
    if flag in ("false", "0"):
        return False
    return f"{key}range" in attrs  # "auto": limited when a range is given (MuJoCo ≥ 2.3)


def actuators_from_mjcf(root: Element, where: str) -> tuple[list[ActuatorDeclaration], list[str]]:
    """(actuators with limits, joints actuated without any limit) from the ``<actuator>`` section."""
    classes = _defaults(root)
    declared, unlimited = [], []
    for section in root.findall("actuator"):
        for element in section:
            attrs = _attributes(element, classes)
            name = attrs.get("name", element.tag)
            place = f"{where}: <{element.tag} name={name!r}>"
            if element.tag == "general":
                gain, bias = attrs.get("gaintype", "fixed"), attrs.get("biastype", "none")
                if gain != "fixed" or bias != "none":
                    raise RobotFileFormatError(f"{place}: only force actuators (motors) are supported, not "
                                               f"gaintype={gain} biastype={bias}")
                gains = _floats(attrs.get("gainprm"), place)
                gain_value = float(gains[0]) if gains is not None and gains.size else 1.0
            elif element.tag == "motor":
                gain_value = 1.0
            else:
                raise RobotFileFormatError(f"{place}: <{element.tag}> is a servo, not a force actuator; pmsing "
                                           "accepts <motor> (or <general> with a fixed gain and no bias)")
            joint = attrs.get("joint")
            if joint is None:
                raise RobotFileFormatError(f"{place}: only joint transmissions are supported (joint=...)")
            gear = _floats(attrs.get("gear", "1"), f"{place} gear")
            scale = float(gear[0]) * gain_value
            low, high = -np.inf, np.inf
            if _limited(attrs, "ctrl"):
                ctrl = _floats(attrs.get("ctrlrange"), f"{place} ctrlrange", 2)
                if ctrl is None:
                    raise RobotFileFormatError(f"{place}: ctrllimited without ctrlrange")
                low, high = ctrl[0] * gain_value, ctrl[1] * gain_value
                if gain_value < 0:
                    low, high = high, low
            if _limited(attrs, "force"):
                force = _floats(attrs.get("forcerange"), f"{place} forcerange", 2)
                if force is None:
                    raise RobotFileFormatError(f"{place}: forcelimited without forcerange")
                low, high = max(low, force[0]), min(high, force[1])
            if not np.isfinite(low) or not np.isfinite(high):
                unlimited.append(joint)
                continue
            lo, hi = sorted((scale * low, scale * high))
            if not lo < hi:
                raise RobotFileFormatError(f"{place}: the joint force range [{lo:g}, {hi:g}] is empty")
            declared.append(ActuatorDeclaration(joint=joint, force_min=float(lo), force_max=float(hi)))
    return declared, unlimited


def _check_structure(root: Element, where: str, folder: str, limits: ResourceLimits) -> None:
    for tag in REFUSED_ELEMENTS:
        if root.find(f".//{tag}") is not None:
            raise RobotFileFormatError(f"{where}: <{tag}> is not supported (it reads other files or generates bodies)")
    bodies = root.findall(".//body")
    joints = root.findall(".//joint") + root.findall(".//freejoint")
    if len(bodies) > limits.max_joints or len(joints) > limits.max_joints:
        raise RobotFileFormatError(f"{where}: {max(len(bodies), len(joints))} bodies or joints exceed the limit "
                                   f"of {limits.max_joints}")

    def depth(element: Element, level: int) -> None:
        if level > limits.max_depth:
            raise RobotFileFormatError(f"{where}: bodies nested deeper than {limits.max_depth}")
        for child in element.findall("body"):
            depth(child, level + 1)

    for world in root.findall("worldbody"):
        depth(world, 0)  # a free joint is accepted: a platform held only by equalities has one
    base = os.path.realpath(folder)
    for tag, attribute in FILE_ATTRIBUTES.items():
        for element in root.iter(tag):
            name = element.get(attribute)
            if name is None:
                continue
            if os.path.isabs(name) or "://" in name:
                raise RobotFileFormatError(f"{where}: <{tag} {attribute}={name!r}>: only relative paths inside "
                                           "the file's directory are accepted")
            resolved = os.path.realpath(os.path.join(base, _asset_dir(root, tag), name))
            if os.path.commonpath([resolved, base]) != base:
                raise RobotFileFormatError(f"{where}: <{tag} {attribute}={name!r}> points outside the file's directory")


def _asset_dir(root: Element, tag: str) -> str:
    compiler = root.find("compiler")
    if compiler is None:
        return ""
    key = {"mesh": "meshdir", "hfield": "meshdir", "skin": "meshdir", "texture": "texturedir"}[tag]
    value = compiler.get(key, compiler.get("assetdir", ""))
    if os.path.isabs(value) or ".." in value.replace("\\", "/").split("/"):
        raise RobotFileFormatError(f"<compiler {key}={value!r}>: only relative directories inside the file's "
                                   "directory are accepted")
    return value


def _prepared_text(root: Element, folder: str) -> str:
    """The MJCF text Pinocchio reads: one top-level body, asset directories made absolute."""
    world = root.find("worldbody")
    if world is not None:
        tops = world.findall("body")
        if len(tops) > 1:
            wrapper = Element("body", {"name": ROOT_BODY, "pos": "0 0 0"})
            for body in tops:
                world.remove(body)
                wrapper.append(body)
            world.append(wrapper)
    compiler = root.find("compiler")
    if compiler is None:
        compiler = Element("compiler")
        root.insert(0, compiler)
    for key, tag in (("meshdir", "mesh"), ("texturedir", "texture")):
        compiler.set(key, os.path.join(os.path.realpath(folder), _asset_dir(root, tag)))
    compiler.attrib.pop("assetdir", None)
    return tostring(root, encoding="unicode")


class _MJCFSource:
    """The prepared text in a private temporary file while Pinocchio reads it."""

    def __init__(self, text: str) -> None:
        self.text = text

    def build(self, read: Callable[[str], object]):
        """``read(filename)`` on the prepared text written to a private file."""
        with tempfile.TemporaryDirectory(prefix="pmsing-mjcf-") as folder:
            name = os.path.join(folder, "model.xml")
            with open(name, "w", encoding="utf-8") as stream:
                stream.write(self.text)
            capture = captured_stderr()
            try:
                with capture:
                    return read(name)
            except Exception as exc:  # Pinocchio raises plain ValueError/RuntimeError
                detail = " ".join((str(exc) or capture.text).split())[:300]
                raise RobotFileFormatError(f"Pinocchio's MJCF reader refused the file ({detail})") from None


def reference_positions(root: Element, where: str) -> dict[str, float]:
    """qpos0 of the hinge and slide joints whose ``ref`` is not zero (rad or m): MJCF's reference
    configuration, which pmsing uses as the home seed (Pinocchio's neutral configuration is zero)."""
    compiler = root.find("compiler")
    degrees = compiler is None or compiler.get("angle", "degree") != "radian"
    classes = _defaults(root)
    refs = {}
    for joint in root.iter("joint"):
        attrs = _attributes(joint, classes)
        if "ref" not in attrs:
            continue
        (value,) = _floats(attrs["ref"], f"{where}: joint {joint.get('name', '?')!r} ref", 1)
        if value != 0.0:
            kind = attrs.get("type", "hinge")
            refs[joint.get("name", "?")] = float(np.radians(value)) if degrees and kind == "hinge" else float(value)
    return refs


def apply_joint_ranges(model, root: Element, where: str) -> None:
    """Set the model's position limits from the MJCF ranges (absolute joint positions, as MuJoCo reads
    them; Pinocchio 4.1 offsets them by a joint's ``ref``), and unlimit joints MJCF leaves unlimited."""
    compiler = root.find("compiler")
    degrees = compiler is None or compiler.get("angle", "degree") != "radian"
    auto = compiler is None or compiler.get("autolimits", "true") in ("true", "1")
    classes = _defaults(root)
    for joint in root.iter("joint"):
        name = joint.get("name")
        if name is None or not model.existJointName(name):
            continue
        attrs = _attributes(joint, classes)
        kind = attrs.get("type", "hinge")
        if kind not in ("hinge", "slide"):
            continue
        limited = attrs.get("limited", "auto")
        has_range = "range" in attrs
        if limited in ("true", "1") or (limited == "auto" and auto and has_range):
            low, high = _floats(attrs.get("range"), f"{where}: joint {name!r} range", 2)
            if degrees and kind == "hinge":
                low, high = np.radians(low), np.radians(high)
        else:
            low, high = -np.inf, np.inf
        index = model.joints[model.getJointId(name)].idx_q
        model.lowerPositionLimit[index] = low
        model.upperPositionLimit[index] = high


def free_body_poses(model, root: Element, where: str) -> dict[str, tuple[float, ...]]:
    """qpos0 of each free joint: its body's pos and quat as (x, y, z, qx, qy, qz, qw) — Pinocchio's
    reader puts a free body at the origin instead. Free bodies are top-level (MuJoCo's rule)."""
    poses = {}
    world = root.find("worldbody")
    for body in (world.iter("body") if world is not None else []):  # (inside pmsing's static root, if any)
        if body.find("freejoint") is None and not any(j.get("type") == "free" for j in body.findall("joint")):
            continue
        place = f"{where}: free body {body.get('name', '?')!r}"
        if any(body.get(key) is not None for key in ("euler", "axisangle", "xyaxes", "zaxis")):
            raise RobotFileFormatError(f"{place}: give its orientation as quat (euler, axisangle, xyaxes and "
                                       "zaxis are not read for free bodies)")
        pos = _floats(body.get("pos", "0 0 0"), f"{place} pos", 3)
        w, x, y, z = _floats(body.get("quat", "1 0 0 0"), f"{place} quat", 4)
        norm = float(np.sqrt(w * w + x * x + y * y + z * z))
        name = body.get("name")
        if name is None or not model.existFrame(name) or not norm > 0:
            raise RobotFileFormatError(f"{place}: needs a name and a non-zero quat")
        joint = model.names[model.frames[model.getFrameId(name)].parentJoint]
        poses[joint] = tuple(float(v) for v in pos) + (x / norm, y / norm, z / norm, w / norm)
    return poses


def reference_configuration(model, refs: dict) -> np.ndarray:
    """MJCF's qpos0 in Pinocchio's coordinates: joint ``ref`` values and free bodies' poses."""
    import pinocchio as pin

    q = pin.neutral(model)
    for name, value in refs.items():
        if model.existJointName(name):
            joint = model.joints[model.getJointId(name)]
            q[joint.idx_q:joint.idx_q + joint.nq] = value
    return q


def closures_from_equalities(model, equalities: Sequence[Element], where: str, q0=None) -> list:
    """Closure declarations of ``connect`` and ``weld`` equalities, with MuJoCo's rule for the second
    body: its anchor is where the first body's anchor lies at the reference configuration qpos0.

    (Pinocchio 4.1's own constraint builder drops the placement of a body merged into its parent —
    a payload body without a joint — and would tie the wrong points; pmsing computes the anchors.)"""
    import pinocchio as pin

    from .robot_file import ClosureDeclaration

    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model) if q0 is None else q0)

    def frame(name: Optional[str], place: str) -> tuple[str, "pin.SE3"]:
        name = name or "universe"  # body2 defaults to the world
        if name == "world":
            name = "universe"
        if not model.existFrame(name):
            raise RobotFileFormatError(f"{place}: names {name!r}, which is no body or site of the model")
        return name, data.oMf[model.getFrameId(name)]

    closures = []
    for k, element in enumerate(equalities):
        place = f"{where}: <{element.tag} name={element.get('name', '')!r}>"
        name = element.get("name") or f"{element.tag}_{k + 1}"
        if element.tag == "connect" and (element.get("site1") or element.get("site2")):
            (site1, _), (site2, _) = frame(element.get("site1"), place), frame(element.get("site2"), place)
            closures.append(ClosureDeclaration(name=name, type="point", link_a=site1, link_b=site2))
            continue
        body1, pose1 = frame(element.get("body1"), place)
        body2, pose2 = frame(element.get("body2"), place)
        anchor = _floats(element.get("anchor", "0 0 0"), f"{place} anchor", 3)
        point = pose1.act(anchor)  # the anchor in the world at qpos0
        if element.tag == "connect":
            closures.append(ClosureDeclaration(name=name, type="point", link_a=body1, link_b=body2,
                                               xyz_a=tuple(anchor), xyz_b=tuple(pose2.actInv(point))))
            continue
        relpose = element.get("relpose")
        if relpose is not None and _floats(relpose, f"{place} relpose", 7).tolist() != [0, 1, 0, 0, 0, 0, 0]:
            raise RobotFileFormatError(f"{place}: relpose is not supported; the weld must hold at qpos0")
        target = pose1 * pin.SE3(np.eye(3), anchor)  # frame a: body1's frame moved to the anchor
        relative = pose2.actInv(target)
        closures.append(ClosureDeclaration(name=name, type="frame", link_a=body1, link_b=body2,
                                           xyz_a=tuple(anchor), xyz_b=tuple(relative.translation),
                                           rpy_b=tuple(pin.rpy.matrixToRpy(relative.rotation))))
    return closures


#: Relative tolerance under which another declaration's limits equal an MJCF motor's own.
AGREEMENT = 1e-12


def load_mjcf_file(path: str | os.PathLike[str], task=None, actuators: Sequence = (),
                   limits: ResourceLimits = DEFAULT_LIMITS, declared_in: Optional[str] = None) -> RobotFile:
    """Read an MJCF file as a closed chain (see the module docstring). ``task``: ``"FRAME[:AXES]"`` or a
    :class:`TaskDeclaration`; ``actuators``: ``"NAME=MIN:MAX"`` strings or :class:`ActuatorDeclaration`s
    that set or override limits — or, with ``declared_in`` (the file they come from, a robot spec),
    that only fill in motors without ranges: one that contradicts a motor's own range is an error."""
    import pinocchio as pin

    from .pinocchio_source import check_model
    from .robot_file import RobotDeclarations, parse_actuator_spec

    where = os.fspath(path)
    root = read_xml_root(where, limits, "MJCF file", "mujoco")
    folder = os.path.dirname(os.path.abspath(where))
    _check_structure(root, where, folder, limits)
    equalities = []
    for section in root.findall("equality"):
        for element in section:
            if element.get("active", "true") in ("false", "0"):
                continue
            if element.tag not in CLOSURE_EQUALITIES:
                raise RobotFileFormatError(f"{where}: <equality><{element.tag}> is not a loop closure pmsing supports "
                                           "(connect, weld)")
            equalities.append(element)
    declared, unlimited = actuators_from_mjcf(root, where)
    overrides = [a if isinstance(a, ActuatorDeclaration) else parse_actuator_spec(a) for a in actuators]
    by_joint = {a.joint: a for a in declared}
    order = [a.joint for a in declared] + [j for j in unlimited if j not in by_joint]
    for a in overrides:
        stated = by_joint.get(a.joint)
        if declared_in is not None and stated is not None and not (
                np.isclose(a.force_min, stated.force_min, rtol=AGREEMENT, atol=0)
                and np.isclose(a.force_max, stated.force_max, rtol=AGREEMENT, atol=0)):
            raise RobotFileFormatError(f"{declared_in}: actuator {a.joint!r} [{a.force_min:g}, {a.force_max:g}] "
                                       f"contradicts the MJCF motor's [{stated.force_min:g}, {stated.force_max:g}]")
        by_joint[a.joint] = a
        if a.joint not in order:
            order.append(a.joint)
    missing = [j for j in order if j not in by_joint]
    if missing:
        raise RobotFileFormatError(f"{where}: the motor on joint {missing[0]!r} has neither ctrlrange nor forcerange; "
                                   f"give --actuator {missing[0]}=MIN:MAX")
    if not order:
        raise RobotFileFormatError(f"{where}: no <motor> actuators; give --actuator NAME=MIN:MAX")
    option = root.find("option")
    gravity = _floats(option.get("gravity"), f"{where} <option gravity>", 3) if option is not None else None
    gravity = DEFAULT_GRAVITY if gravity is None else tuple(float(g) for g in gravity)
    declaration = required_task(task, where, "an MJCF file")

    source = _MJCFSource(_prepared_text(root, folder))
    model = source.build(pin.buildModelFromMJCF)
    model.gravity.linear = np.asarray(gravity, dtype=float)
    if not model.name or model.name == "mujoco":
        model.name = root.get("model", os.path.splitext(os.path.basename(where))[0])
    for joint in order:
        if not model.existJointName(joint):
            raise UnknownJointError(f"{where}: the actuator on joint {joint!r} names a joint that is not in the model")
    check_model(model, where, limits)
    apply_joint_ranges(model, root, where)
    refs: dict = {**reference_positions(root, where), **free_body_poses(model, root, where)}
    closures = closures_from_equalities(model, equalities, where, reference_configuration(model, refs))
    declarations = RobotDeclarations(task=declaration, closures=tuple(closures),
                                     actuators=tuple(by_joint[j] for j in order), gravity=gravity,
                                     home_x=None, home_seed=refs)

    def visuals(built_model):
        return source.build(lambda name: pin.buildGeomFromMJCF(built_model, name, pin.GeometryType.VISUAL))

    prepared = pin.Model(model)
    return RobotFile(path=where, urdf_text="", declarations=declarations, model_builder=lambda: pin.Model(prepared),
                     visual_builder=visuals, format="mjcf")
