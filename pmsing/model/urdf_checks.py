"""Checks of an untrusted URDF tree before Pinocchio sees it: size, physics, and file references.

Pinocchio's URDF parser allocates per joint (``createData`` grows quadratically with the tree) and
crashes on some deep trees, drops malformed numbers with a warning, and silently ignores a joint
limit with lower > upper. pmsing therefore reads the tree itself first and refuses, naming the link
or joint:

* **Cost**: files over ``max_bytes`` (default 1 MB), more than ``max_joints`` joints (256) or links
  (``max_joints`` + 1), chains deeper than ``max_depth`` (128); links with two parents, or joints
  naming unknown links. Raise the limits with :class:`ResourceLimits` (``--max-joints``, ``--max-bytes``).
* **Physics**: every number in ``<origin>``, ``<mass>``, ``<inertia>``, ``<limit>``, ``<axis>`` and
  ``<dynamics>`` must parse and be finite; masses in [0, ``MAX_MASS``] kg; inertia tensors symmetric
  positive semi-definite with principal moments obeying the triangle inequality (a zero tensor is a
  point mass; a massless link must have a zero tensor); joint limits lower ≤ upper, effort and
  velocity ≥ 0; a zero joint axis is refused.
* **File references** (``<mesh filename>``): a relative path is resolved in the robot file's own
  directory tree, ``package://NAME/...`` in the directory of package NAME as pmsing finds it (an
  ancestor or child folder of the robot file named NAME, or the installed example-robot-data); the
  result must stay inside that directory after resolving links. Absolute paths, ``file://``,
  ``http(s)://`` and other URLs, and ``..`` escapes are refused; only .stl, .dae and .obj meshes are
  accepted. The filenames are rewritten to the resolved absolute paths, so nothing downstream
  resolves a reference on its own. Collada textures are checked when the mesh is loaded for a view
  (:func:`check_mesh_file`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import pathlib
from typing import Optional
from xml.etree.ElementTree import Element

import numpy as np

from .exceptions import RobotFileFormatError

#: Largest accepted link mass (kg).
MAX_MASS = 1e6
#: Largest accepted length, inertia or limit magnitude (m, kg m², N, rad): beyond it the numbers mean nothing.
MAX_MAGNITUDE = 1e9
#: Relative tolerance of the inertia checks (positive semi-definite, triangle inequality).
INERTIA_TOLERANCE = 1e-9
#: Mesh types the viewer loads.
MESH_TYPES = (".stl", ".dae", ".obj")
#: Largest mesh file a view loads (bytes), and texture types a Collada file may reference.
MAX_MESH_BYTES = 64 << 20
TEXTURE_TYPES = (".png", ".jpg", ".jpeg")


@dataclasses.dataclass(frozen=True)
class ResourceLimits:
    """Bounds on an untrusted robot file's size and structure (raise them for large robots)."""

    max_bytes: int = 1 << 20
    max_joints: int = 256
    max_depth: int = 128

    def __post_init__(self) -> None:
        for name in ("max_bytes", "max_joints", "max_depth"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise RobotFileFormatError(f"resource limit {name} must be a positive whole number, got {value!r}")


DEFAULT_LIMITS = ResourceLimits()


def _number(text: Optional[str], where: str, default: Optional[float] = None) -> float:
    if text is None:
        if default is None:
            raise RobotFileFormatError(f"{where}: missing value")
        return default
    try:
        value = float(text)
    except ValueError:
        raise RobotFileFormatError(f"{where}: {text.strip()[:40]!r} is not a number") from None
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise RobotFileFormatError(f"{where}: {text.strip()[:40]} is not a finite number of sensible size")
    return value


def _vector(text: Optional[str], where: str, count: int = 3) -> tuple[float, ...]:
    if text is None:
        return (0.0,) * count
    parts = text.split()
    if len(parts) != count:
        raise RobotFileFormatError(f"{where}: expected {count} numbers, got {text.strip()[:60]!r}")
    return tuple(_number(p, where) for p in parts)


def _check_origin(element: Optional[Element], where: str) -> None:
    if element is not None:
        _vector(element.get("xyz"), f"{where} <origin xyz>")
        _vector(element.get("rpy"), f"{where} <origin rpy>")


def _check_inertial(link: Element, name: str) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    where = f"link {name!r}"
    _check_origin(inertial.find("origin"), where)
    mass_element = inertial.find("mass")
    mass = _number(None if mass_element is None else mass_element.get("value"), f"{where} <mass value>", 0.0)
    if not 0.0 <= mass <= MAX_MASS:
        raise RobotFileFormatError(f"{where}: mass {mass:g} kg must be in [0, {MAX_MASS:g}]")
    element = inertial.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    values = {k: 0.0 for k in keys}
    if element is not None:
        values = {k: _number(element.get(k), f"{where} <inertia {k}>", 0.0) for k in keys}
    tensor = np.array([[values["ixx"], values["ixy"], values["ixz"]],
                       [values["ixy"], values["iyy"], values["iyz"]],
                       [values["ixz"], values["iyz"], values["izz"]]])
    scale = float(np.abs(tensor).max())
    if scale == 0.0:
        return  # a point mass (or a massless link)
    if mass == 0.0:
        raise RobotFileFormatError(f"{where}: a massless link cannot have a non-zero inertia tensor")
    moments = np.linalg.eigvalsh(tensor)
    slack = INERTIA_TOLERANCE * scale
    if moments[0] < -slack:
        raise RobotFileFormatError(f"{where}: the inertia tensor is not positive semi-definite "
                                   f"(principal moments {', '.join(f'{m:.4g}' for m in moments)})")
    if moments[0] + moments[1] < moments[2] - slack:
        raise RobotFileFormatError(f"{where}: the inertia tensor violates the triangle inequality "
                                   f"(principal moments {', '.join(f'{m:.4g}' for m in moments)}): no rigid body has it")


def _check_joint(joint: Element, name: str) -> None:
    where = f"joint {name!r}"
    _check_origin(joint.find("origin"), where)
    kind = joint.get("type", "")
    axis = joint.find("axis")
    if axis is not None and kind in ("revolute", "continuous", "prismatic", "planar"):
        if not any(_vector(axis.get("xyz"), f"{where} <axis xyz>")):
            raise RobotFileFormatError(f"{where}: the axis is zero")
    limit = joint.find("limit")
    if limit is not None:
        lower = _number(limit.get("lower"), f"{where} <limit lower>", 0.0)
        upper = _number(limit.get("upper"), f"{where} <limit upper>", 0.0)
        if lower > upper:
            raise RobotFileFormatError(f"{where}: limit lower {lower:g} is above upper {upper:g}")
        for key in ("effort", "velocity"):
            if _number(limit.get(key), f"{where} <limit {key}>", 0.0) < 0:
                raise RobotFileFormatError(f"{where}: limit {key} must not be negative")
    dynamics = joint.find("dynamics")
    if dynamics is not None:
        for key in ("damping", "friction"):
            if _number(dynamics.get(key), f"{where} <dynamics {key}>", 0.0) < 0:
                raise RobotFileFormatError(f"{where}: {key} must not be negative")


def check_tree(root: Element, path: str, limits: ResourceLimits = DEFAULT_LIMITS) -> None:
    """Size, structure and physics of the ``<robot>`` tree (see the module doc); raises naming the place."""
    links = root.findall("link")
    joints = root.findall("joint")
    if len(joints) > limits.max_joints or len(links) > limits.max_joints + 1:
        raise RobotFileFormatError(
            f"{path}: {len(joints)} joints and {len(links)} links exceed the limit of {limits.max_joints} joints "
            "(raise it with --max-joints)")
    names = [link.get("name") for link in links]
    if any(not n for n in names):
        raise RobotFileFormatError(f"{path}: a <link> has no name")
    if len(set(names)) != len(names):
        raise RobotFileFormatError(f"{path}: link names must be unique")
    known = set(names)
    parent_of: dict[str, str] = {}
    for joint in joints:
        name = joint.get("name") or "?"
        parent, child = joint.find("parent"), joint.find("child")
        p = None if parent is None else parent.get("link")
        c = None if child is None else child.get("link")
        if p not in known or c not in known:
            raise RobotFileFormatError(f"{path}: joint {name!r} names a parent or child link that does not exist")
        if c in parent_of:
            raise RobotFileFormatError(f"{path}: link {c!r} has two parent joints (a URDF is a tree; "
                                       "close loops with <closure>)")
        parent_of[c] = p
        _check_joint(joint, name)
    for link, name in zip(links, names):
        _check_inertial(link, name)
    depth: dict[str, int] = {}
    for name in names:
        chain, node = [], name
        while node in parent_of and node not in depth:
            chain.append(node)
            node = parent_of[node]
            if len(chain) > limits.max_depth:
                raise RobotFileFormatError(f"{path}: a chain deeper than {limits.max_depth} joints, or a cycle, "
                                           f"through link {name!r}")
        base = depth.get(node, 0)
        for k, item in enumerate(reversed(chain)):
            depth[item] = base + k + 1


def _package_root(package: str, robot_dir: pathlib.Path) -> Optional[pathlib.Path]:
    """Where package NAME is, as pmsing resolves it (never an environment search path)."""
    for ancestor in [robot_dir, *robot_dir.parents]:
        if ancestor.name == package:
            return ancestor
        if (ancestor / package).is_dir():
            return ancestor / package
    if package == "example-robot-data":
        from .example_robots import example_robot_data_dir

        return example_robot_data_dir().parent
    return None


def resolve_mesh(filename: str, robot_path: str, types: tuple[str, ...] = MESH_TYPES) -> str:
    """The confined absolute path of a ``<mesh filename>`` (see the module doc), or an error."""
    where = f"{robot_path}: mesh {filename[:120]!r}"
    text = filename.strip()
    robot_dir = pathlib.Path(os.path.abspath(robot_path)).parent
    if text.startswith("package://"):
        rest = text[len("package://"):]
        package, _, relative = rest.partition("/")
        if not relative:
            raise RobotFileFormatError(f"{where}: package://NAME/PATH expected")
        # An empty NAME (package:///part.stl, as onshape-to-robot writes) is the robot file's folder.
        root = robot_dir if not package else _package_root(package, robot_dir)
        if root is None:
            raise RobotFileFormatError(f"{where}: package {package!r} not found beside the robot file")
    elif "://" in text or text.startswith(("file:", "http:", "https:", "ftp:", "data:")):
        raise RobotFileFormatError(f"{where}: URLs are refused; give a path relative to the robot file")
    elif os.path.isabs(text) or text.startswith("~"):
        raise RobotFileFormatError(f"{where}: absolute paths are refused; give a path relative to the robot file")
    else:
        root, relative = robot_dir, text
    if pathlib.PurePosixPath(relative).suffix.lower() not in types:
        raise RobotFileFormatError(f"{where}: only {', '.join(types)} files are accepted here")
    resolved = (root / relative).resolve()
    root = root.resolve()
    if resolved != root and root not in resolved.parents:
        raise RobotFileFormatError(f"{where}: resolves outside {root}")
    return str(resolved)


def confine_meshes(root: Element, robot_path: str) -> bool:
    """Rewrite every ``<mesh filename>`` (and ``<texture filename>``) to its confined absolute path,
    and check the geometry's numbers (mesh scale, box size, radii, lengths: finite and positive);
    True if any filename changed."""
    changed = False
    for element in list(root.iter("mesh")) + list(root.iter("texture")):
        filename = element.get("filename")
        if filename is None:
            if element.tag == "texture":
                continue
            raise RobotFileFormatError(f"{robot_path}: a <mesh> has no filename")
        resolved = resolve_mesh(filename, robot_path, TEXTURE_TYPES if element.tag == "texture" else MESH_TYPES)
        if resolved != filename:
            element.set("filename", resolved)
            changed = True
    for tag, keys in (("mesh", ("scale",)), ("box", ("size",)), ("sphere", ("radius",)),
                      ("cylinder", ("radius", "length")), ("capsule", ("radius", "length"))):
        for element in root.iter(tag):
            for key in keys:
                text = element.get(key)
                if text is None:
                    continue
                values = [_number(v, f"{robot_path}: <{tag} {key}>") for v in text.split()]
                if not values or any(v <= 0 for v in values):
                    raise RobotFileFormatError(f"{robot_path}: <{tag} {key}> must hold positive numbers")
    return changed


def check_mesh_file(filename: str) -> None:
    """Before a view loads a mesh: it exists, is not too large, and a Collada file's textures
    (``<init_from>``) are image files inside the mesh's own directory."""
    try:
        size = os.path.getsize(filename)
    except OSError:
        raise RobotFileFormatError(f"mesh {filename}: no such file") from None
    if size > MAX_MESH_BYTES:
        raise RobotFileFormatError(f"mesh {filename}: {size} bytes exceed the {MAX_MESH_BYTES}-byte limit")
    if not filename.lower().endswith(".dae"):
        return
    import defusedxml
    import defusedxml.ElementTree as safe_et

    try:
        with open(filename, "rb") as stream:
            document = safe_et.fromstring(stream.read(), forbid_dtd=True)
    except (defusedxml.DefusedXmlException, safe_et.ParseError, OSError) as exc:
        raise RobotFileFormatError(f"mesh {filename}: not a safe Collada file ({type(exc).__name__})") from None
    folder = pathlib.Path(filename).resolve().parent
    for image in document.iter():
        if image.tag.split("}")[-1] != "image":
            continue
        for element in image.iter():  # <init_from>file</init_from> (1.4) or <init_from><ref>file</ref> (1.5)
            if element.tag.split("}")[-1] not in ("init_from", "ref") or not (element.text or "").strip():
                continue
            reference = element.text.strip()
            if "://" in reference or reference.startswith(("file:", "/", "~")) or os.path.isabs(reference):
                raise RobotFileFormatError(
                    f"mesh {filename}: texture {reference[:80]!r} is outside the mesh's directory")
            target = (folder / reference).resolve()
            if folder not in target.parents or target.suffix.lower() not in TEXTURE_TYPES:
                raise RobotFileFormatError(
                    f"mesh {filename}: texture {reference[:80]!r} is outside the mesh's directory "
                    f"or not one of {', '.join(TEXTURE_TYPES)}")


class captured_stderr:
    """Capture what native code (Pinocchio's URDF parser) writes to file descriptor 2.

    ``with captured_stderr() as capture: ...`` then ``capture.text``: the parser's chatter never
    reaches the user's terminal; pmsing turns what matters into its own one-line error.
    """

    def __enter__(self) -> "captured_stderr":
        import sys
        import tempfile

        self.text = ""
        try:
            sys.stderr.flush()
            self._saved = os.dup(2)
        except (OSError, ValueError):  # no real stderr (embedded interpreters)
            self._saved = None
            return self
        self._file = tempfile.TemporaryFile()
        os.dup2(self._file.fileno(), 2)
        return self

    def __exit__(self, *exc) -> None:
        if self._saved is None:
            return
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._file.seek(0)
        self.text = self._file.read(64 << 10).decode("utf-8", "replace")
        self._file.close()
