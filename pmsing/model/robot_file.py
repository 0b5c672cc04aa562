"""Reading a closed-chain robot file: a URDF tree plus pmsing's declarations.

A robot file is a standard URDF whose ``<robot>`` element also holds one ``<pmsing>`` element, which
URDF parsers (Pinocchio, yourdfpy, ROS) ignore::

    <pmsing version="1">
      <task frame="end_effector" type="translation" axes="x y"/>   <!-- or type="se3", or "joints" -->
      <gravity xyz="2 -8 0"/>                                       <!-- m/s^2, world frame -->
      <closure name="c1" type="point" link_a="ee" link_b="leg2_tip"
               xyz_a="0 0 0" rpy_a="0 0 0" xyz_b="0 0 0" rpy_b="0 0 0"    <!-- or type="frame" -->
               damping="0" joints_in_series="1"/>     <!-- point closures: the joint's damping -->
      <actuator joint="leg1_slide" min="-1800" max="2100"/>         <!-- N (prismatic) or N m (revolute) -->
      <home x="0.5 0.25"> <seed joint="leg1_base" position="-1.107"/> </home>
    </pmsing>

Robot files are untrusted data: the XML is parsed by :mod:`defusedxml` with document type
declarations forbidden, so no entity (internal or external) is ever expanded and nothing is fetched.
Only a file that passed this check is handed to Pinocchio's URDF parser.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, Callable, Optional
from xml.etree.ElementTree import Element

import defusedxml
import defusedxml.ElementTree as safe_et
import numpy as np

from ..files import read_text_bounded
from .exceptions import RobotFileFormatError, RobotFileNotFoundError
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits, check_tree, confine_meshes

#: Largest magnitude of a declared number (forces, offsets, coordinates); gravity has its own bound (m/s²).
MAX_DECLARED_MAGNITUDE = 1e9
MAX_GRAVITY = 1e3

#: Versions of the ``<pmsing>`` element this release reads.
SUPPORTED_VERSIONS = ("1",)

#: Task types a robot file may declare.
TASK_TYPES = ("translation", "se2", "se3", "joints")
#: Closure types: two points that coincide (3 rows), a hinge — the origins coincide and the z axes
#: align, rotation about them free (5 rows) — or two frames that coincide (6 rows).
CLOSURE_TYPES = ("point", "revolute", "frame")


@dataclasses.dataclass(frozen=True)
class ClosureDeclaration:
    """Loop closure: the frame ``xyz_a/rpy_a`` on link_a coincides with ``xyz_b/rpy_b`` on link_b."""

    name: str
    type: str
    link_a: str
    link_b: str
    xyz_a: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy_a: tuple[float, float, float] = (0.0, 0.0, 0.0)
    xyz_b: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy_b: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: Viscous damping of each rotational joint the point closure stands for (N m s/rad), as URDF
    #: ``<dynamics damping>`` for tree joints.
    damping: float = 0.0
    #: Rotational joints in series that the closure stands for, through bodies whose rotational
    #: inertia is neglected (the leg pair's end effector: one revolute joint per leg). A damping d per
    #: joint then acts as d / joints_in_series on the relative rotation of the two frames.
    joints_in_series: int = 1


@dataclasses.dataclass(frozen=True)
class ActuatorDeclaration:
    """An actuated one-DOF joint and its force range [min, max] (N or N m); min < max."""

    joint: str
    force_min: float
    force_max: float


@dataclasses.dataclass(frozen=True)
class TaskDeclaration:
    """The task frame and its independent coordinates.

    * ``translation``: the world coordinates ``axes`` (a subset of x, y, z) of the frame's origin;
    * ``se3``: the frame's full pose;
    * ``joints``: the actuated joints' positions (open chains: task space = joint space).
    """

    type: str
    frame: Optional[str] = None
    axes: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class RobotDeclarations:
    """Everything a robot file declares beyond its URDF tree."""

    task: TaskDeclaration
    closures: tuple[ClosureDeclaration, ...]
    actuators: tuple[ActuatorDeclaration, ...]
    gravity: tuple[float, float, float]
    home_x: Optional[tuple[float, ...]]
    home_seed: dict[str, float]


@dataclasses.dataclass(frozen=True)
class RobotFile:
    """A robot's source: a URDF text (checked safe) and its declarations, or — for robots described in
    another format or handed over as a Pinocchio model — a builder of the tree model (a fresh model at
    each call) and optionally of its visual geometry."""

    path: str
    urdf_text: str
    declarations: RobotDeclarations
    #: Builds the kinematic tree (``pinocchio.Model``); None: ``urdf_text`` is the tree.
    model_builder: Optional[Callable[[], Any]] = None
    #: Builds the visual ``pinocchio.GeometryModel`` for a model; None: from ``urdf_text`` (if any).
    visual_builder: Optional[Callable[[Any], Any]] = None
    #: Where the robot came from: "urdf", "mjcf", "gepetto", "pinocchio", ...
    format: str = "urdf"
    #: Things the reader assumed that the user should know (the CLI prints them as notes).
    notices: tuple[str, ...] = ()
    #: A tree configuration to start the home pose from (an assembly mode chosen with
    #: ``ClosedChainRobot.with_mode``); None: the declared seeds.
    home_configuration: Optional[tuple[float, ...]] = None


def declared_numbers(text: Optional[str], count: Optional[int], where: str, commas: bool = True) -> tuple[float, ...]:
    """The numbers of an untrusted file's attribute or element text: ``count`` of them (any count with
    None), finite, within ±MAX_DECLARED_MAGNITUDE; separated by spaces (and commas, with ``commas``).
    One-line errors naming ``where``."""
    if text is None:
        raise RobotFileFormatError(f"{where}: missing value")
    try:
        values = tuple(float(v) for v in (text.replace(",", " ") if commas else text).split())
    except ValueError:
        raise RobotFileFormatError(f"{where}: {text!r} is not a list of numbers") from None
    if count is not None and len(values) != count:
        raise RobotFileFormatError(f"{where}: expected {count} numbers, got {len(values)}")
    if not all(np.isfinite(values)):
        raise RobotFileFormatError(f"{where}: {text[:60]!r} contains a non-finite number")
    if any(abs(v) > MAX_DECLARED_MAGNITUDE for v in values):
        raise RobotFileFormatError(f"{where}: {text[:60]!r} holds a number beyond ±{MAX_DECLARED_MAGNITUDE:g}")
    return values


def _required(element: Element, attribute: str, where: str) -> str:
    value = element.get(attribute)
    if value is None or not value.strip():
        raise RobotFileFormatError(f"{where}: attribute '{attribute}' is required")
    return value.strip()


def _parse_task(element: Optional[Element]) -> TaskDeclaration:
    if element is None:
        raise RobotFileFormatError("<pmsing> must declare a <task>")
    task_type = _required(element, "type", "<task>")
    if task_type not in TASK_TYPES:
        raise RobotFileFormatError(f"<task>: type {task_type!r} is not one of {', '.join(TASK_TYPES)}")
    if task_type == "joints":
        return TaskDeclaration(type=task_type)
    frame = _required(element, "frame", "<task>")
    axes: tuple[str, ...] = ()
    if task_type == "translation":
        axes = tuple(_required(element, "axes", "<task>").replace(",", " ").split())
        if not axes or any(a not in "xyz" for a in axes) or len(set(axes)) != len(axes):
            raise RobotFileFormatError(f"<task>: axes {axes} must be distinct names among x, y, z")
    return TaskDeclaration(type=task_type, frame=frame, axes=axes)


def _parse_closure(element: Element, index: int) -> ClosureDeclaration:
    where = f"<closure> #{index + 1}"
    name = element.get("name", f"closure_{index + 1}")
    closure_type = _required(element, "type", where)
    if closure_type not in CLOSURE_TYPES:
        raise RobotFileFormatError(f"{where}: type {closure_type!r} is not one of {', '.join(CLOSURE_TYPES)}")
    kwargs: dict = {}
    for key in ("xyz_a", "rpy_a", "xyz_b", "rpy_b"):
        if element.get(key) is not None:
            kwargs[key] = declared_numbers(element.get(key), 3, f"{where} {key}")
    if element.get("damping") is not None:
        if closure_type not in ("point", "revolute"):
            raise RobotFileFormatError(f"{where}: damping applies to point and revolute closures (rotational "
                                       "joints) only")
        (kwargs["damping"],) = declared_numbers(element.get("damping"), 1, f"{where} damping")
        if kwargs["damping"] < 0:
            raise RobotFileFormatError(f"{where}: damping {kwargs['damping']} must not be negative")
    if element.get("joints_in_series") is not None:
        text = element.get("joints_in_series").strip()
        if closure_type != "point" or not text.isdigit() or int(text) < 1:
            raise RobotFileFormatError(
                f"{where}: joints_in_series must be a whole number ≥ 1 on a point closure, got {text!r}")
        kwargs["joints_in_series"] = int(text)
    return ClosureDeclaration(
        name=name,
        type=closure_type,
        link_a=_required(element, "link_a", where),
        link_b=_required(element, "link_b", where),
        **kwargs,
    )


def _parse_actuator(element: Element, index: int) -> ActuatorDeclaration:
    where = f"<actuator> #{index + 1}"
    joint = _required(element, "joint", where)
    (force_min,) = declared_numbers(element.get("min"), 1, f"{where} min")
    (force_max,) = declared_numbers(element.get("max"), 1, f"{where} max")
    if not force_min < force_max:
        raise RobotFileFormatError(f"{where} ({joint}): min {force_min} must be below max {force_max}")
    return ActuatorDeclaration(joint=joint, force_min=force_min, force_max=force_max)


def parse_declarations(root: Element) -> RobotDeclarations:
    """Read the ``<pmsing>`` element of a parsed ``<robot>`` element."""
    blocks = root.findall("pmsing")
    if len(blocks) != 1:
        raise RobotFileFormatError(
            f"a closed-chain robot file needs exactly one <pmsing> element, found {len(blocks)}"
        )
    block = blocks[0]
    version = block.get("version", "1").strip()
    if version not in SUPPORTED_VERSIONS:
        raise RobotFileFormatError(f'<pmsing version="{version[:20]}"> is not supported; this release reads '
                                   f"version {', '.join(SUPPORTED_VERSIONS)}")
    task = _parse_task(block.find("task"))
    closures = tuple(_parse_closure(e, i) for i, e in enumerate(block.findall("closure")))
    names = [c.name for c in closures]
    if len(set(names)) != len(names):
        raise RobotFileFormatError(f"closure names must be unique: {names}")
    actuators = tuple(_parse_actuator(e, i) for i, e in enumerate(block.findall("actuator")))
    if not actuators:
        raise RobotFileFormatError("<pmsing> must declare at least one <actuator>")
    joints = [a.joint for a in actuators]
    if len(set(joints)) != len(joints):
        raise RobotFileFormatError(f"a joint is actuated twice: {joints}")
    gravity_element = block.find("gravity")
    gravity = (0.0, 0.0, -9.81)
    if gravity_element is not None:
        gravity = declared_numbers(gravity_element.get("xyz"), 3, "<gravity> xyz")
        if float(np.linalg.norm(gravity)) > MAX_GRAVITY:
            raise RobotFileFormatError(f"<gravity> xyz: |g| = {np.linalg.norm(gravity):.4g} m/s² exceeds {MAX_GRAVITY:g}")
    home_x = None
    home_seed: dict[str, float] = {}
    home = block.find("home")
    if home is not None:
        if home.get("x") is not None:
            home_x = declared_numbers(home.get("x"), None, "<home> x")
        for i, seed in enumerate(home.findall("seed")):
            where = f"<home><seed> #{i + 1}"
            (position,) = declared_numbers(seed.get("position"), 1, f"{where} position")
            home_seed[_required(seed, "joint", where)] = position
    return RobotDeclarations(
        task=task,
        closures=closures,
        actuators=actuators,
        gravity=gravity,  # type: ignore[arg-type]
        home_x=home_x,
        home_seed=home_seed,
    )


def parse_robot_text(text: str, path: str = "<string>",
                     limits: ResourceLimits = DEFAULT_LIMITS) -> tuple[Element, str]:
    """Parse robot XML safely (no DTD, hence no entity expansion and no external fetch), check the
    tree's size and physics (:mod:`.urdf_checks`), and confine its mesh references; returns the root
    and the text Pinocchio is to read (mesh filenames rewritten to resolved absolute paths)."""
    if len(text) > limits.max_bytes:
        raise RobotFileFormatError(f"{path}: {len(text)} bytes exceed the {limits.max_bytes}-byte limit "
                                   "(raise it with --max-bytes)")
    try:
        root = safe_et.fromstring(text, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    except defusedxml.DefusedXmlException as exc:
        raise RobotFileFormatError(f"{path}: unsafe XML refused ({type(exc).__name__})") from None
    except safe_et.ParseError as exc:
        raise RobotFileFormatError(f"{path}: malformed XML: {exc}") from None
    except RecursionError:
        raise RobotFileFormatError(f"{path}: XML nested too deeply") from None
    if root.tag != "robot":
        raise RobotFileFormatError(f"{path}: the root element is <{root.tag}>, not <robot>")
    check_tree(root, path, limits)
    if confine_meshes(root, path):
        from xml.etree.ElementTree import tostring

        text = tostring(root, encoding="unicode")
    return root, text


def read_urdf_text(path: str | os.PathLike[str], limits: ResourceLimits = DEFAULT_LIMITS) -> str:
    """Read a file as UTF-8 text (at most ``limits.max_bytes``), mapping I/O failures to
    :class:`RobotFileNotFoundError`."""
    return read_text_bounded(path, limits.max_bytes, "robot file", RobotFileNotFoundError, RobotFileFormatError,
                             " (raise it with --max-bytes)")


def open_chain_declarations(root: Element, path: str) -> RobotDeclarations:
    """Declarations for a plain URDF used as an open chain: task = joint space, every revolute and
    prismatic joint actuated with its URDF effort limit [−effort, effort], gravity −9.81 m/s² in z."""
    actuators = []
    for joint in root.findall("joint"):
        if joint.get("type") not in ("revolute", "prismatic"):
            continue
        limit = joint.find("limit")
        name = joint.get("name", "?")
        effort = declared_numbers(limit.get("effort", "0"), 1, f"joint {name!r} <limit effort>")[0] if limit is not None else 0.0
        if not effort > 0:
            raise RobotFileFormatError(f"{path}: joint {name!r} has no positive effort limit to actuate it with")
        actuators.append(ActuatorDeclaration(joint=name, force_min=-effort, force_max=effort))
    if not actuators:
        raise RobotFileFormatError(f"{path}: no revolute or prismatic joint to actuate")
    return RobotDeclarations(task=TaskDeclaration(type="joints"), closures=(), actuators=tuple(actuators),
                             gravity=(0.0, 0.0, -9.81), home_x=None, home_seed={})


def load_open_chain_file(path: str | os.PathLike[str], limits: ResourceLimits = DEFAULT_LIMITS) -> RobotFile:
    """Read a plain URDF as an open chain (see :func:`open_chain_declarations`)."""
    text = read_urdf_text(path, limits)
    root, text = parse_robot_text(text, os.fspath(path), limits)
    return RobotFile(path=os.fspath(path), urdf_text=text, declarations=open_chain_declarations(root, os.fspath(path)))


def load_robot_file(path: str | os.PathLike[str], limits: ResourceLimits = DEFAULT_LIMITS) -> RobotFile:
    """Read and check a closed-chain robot file (URDF + ``<pmsing>`` declarations)."""
    text = read_urdf_text(path, limits)
    root, text = parse_robot_text(text, os.fspath(path), limits)
    try:
        declarations = parse_declarations(root)
    except RobotFileFormatError as exc:
        raise RobotFileFormatError(f"{os.fspath(path)}: {exc}") from None
    return RobotFile(path=os.fspath(path), urdf_text=text, declarations=declarations)


def parse_task_spec(text: str) -> TaskDeclaration:
    """``FRAME[:AXES]`` → a task declaration: AXES ``x,y`` (any distinct subset of x, y, z; default
    x,y,z) for a translation task, ``se2`` for a planar pose, ``se3`` for a full pose."""
    frame, _, axes_text = str(text).partition(":")
    frame = frame.strip()
    if not frame or len(text) > 200:
        raise RobotFileFormatError(f"--task {text!r}: expected FRAME[:AXES], e.g. ee:x,y or platform:se3")
    kind = axes_text.strip().lower()
    if kind in ("se2", "se3"):
        return TaskDeclaration(type=kind, frame=frame)
    axes = tuple(kind.replace(",", " ").split()) if kind else ("x", "y", "z")
    if not axes or any(a not in ("x", "y", "z") for a in axes) or len(set(axes)) != len(axes):
        raise RobotFileFormatError(f"--task {text!r}: AXES must be distinct names among x, y, z, or se2 or se3")
    return TaskDeclaration(type="translation", frame=frame, axes=axes)


def parse_actuator_spec(text: str) -> ActuatorDeclaration:
    """``NAME=MIN:MAX`` → an actuator declaration (N or N·m; MIN < MAX, finite, within ±1e9)."""
    name, sep, bounds = str(text).partition("=")
    low, sep2, high = bounds.partition(":")
    try:
        force_min, force_max = float(low), float(high)
    except ValueError:
        force_min = force_max = float("nan")
    if not (sep and sep2 and name.strip()) or not (math.isfinite(force_min) and math.isfinite(force_max)):
        raise RobotFileFormatError(f"--actuator {text!r}: expected NAME=MIN:MAX with finite numbers, e.g. a1=-20:20")
    if not force_min < force_max or max(abs(force_min), abs(force_max)) > MAX_DECLARED_MAGNITUDE:
        raise RobotFileFormatError(f"--actuator {text!r}: MIN < MAX within ±{MAX_DECLARED_MAGNITUDE:g} is required")
    return ActuatorDeclaration(joint=name.strip(), force_min=force_min, force_max=force_max)


def required_task(task, where: str, source: str) -> TaskDeclaration:
    """The task of a format that names none: ``task`` as given (``FRAME[:AXES]`` or a declaration),
    or a one-line error saying ``--task`` is needed."""
    if task is None:
        raise RobotFileFormatError(f"{where}: {source} names no task frame; give --task FRAME[:AXES] "
                                   "(e.g. ee:x,y or platform:se3)")
    return task if isinstance(task, TaskDeclaration) else parse_task_spec(task)


def xml_root_tag(text: str) -> str:
    """The root element's name of an XML text's first 4 kB (after the declaration, comments and a
    DOCTYPE — which the readers then refuse), or ""."""
    head = text.lstrip()[:4096]
    if head.startswith("<?xml"):
        head = head[head.find("?>") + 2:].lstrip()
    while head.startswith(("<!--", "<!DOCTYPE")):
        if head.startswith("<!--"):
            head = head[head.find("-->") + 3:].lstrip()
            continue
        bracket, close = head.find("["), head.find(">")
        end = head.find("]>", bracket) + 2 if 0 <= bracket < close else close + 1
        head = head[end:].lstrip() if end > 0 else ""
    if not head.startswith("<"):
        return ""
    name = head[1:].split(None, 1)[0] if head[1:].split(None, 1) else ""
    return name.rstrip(">/")


def read_xml_root(path: str, limits: ResourceLimits, what: str, root_tag: str) -> Element:
    """An untrusted XML robot file's root element: bounded in size, parsed by defusedxml (no DTD, no
    entities), its root named ``root_tag``; one-line errors otherwise."""
    from .exceptions import RobotFileNotFoundError

    text = read_text_bounded(path, limits.max_bytes, what, RobotFileNotFoundError, RobotFileFormatError)
    try:
        root = safe_et.fromstring(text)
    except Exception as exc:
        raise RobotFileFormatError(f"{path}: not safe, well-formed XML ({' '.join(str(exc).split())[:200]})") from None
    if root.tag != root_tag:
        raise RobotFileFormatError(f"{path}: the root element is <{root.tag}>, not <{root_tag}>")
    return root
