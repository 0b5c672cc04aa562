"""Robot spec files: a YAML file naming a model beside it and adding pmsing's declarations, so a robot
described elsewhere needs no edits to its own file.

```yaml
model: five_bar_tree.urdf        # a plain URDF or an MJCF file, relative to this file, inside its folder
task: ee:x,y                     # FRAME[:AXES] (x,y | x,z | x,y,z | se2 | se3), or {frame:, type:, axes:}
closures:                        # as <closure> of a robot file: name, type (point|revolute|frame),
  - {name: tip, type: point, link_a: ee, link_b: distal2_tip}   # link_a/b, xyz_a/b, rpy_a/b, damping
actuators:                       # joint and force range (N or N·m)
  - {joint: a1, min: -15, max: 15}
gravity: [0, -9.81, 0]           # m/s²
home: {x: [0.1, 0.3], seeds: {a1: 0.0}}
```

For a URDF model every declaration comes from the spec (the URDF must not have its own ``<pmsing>``
block). For an MJCF model, what the file already states — its connect/weld closures, its motors and
their ranges, ``<option gravity>`` — need not be repeated; the spec's closures are added (e.g. a
``revolute`` closure MJCF cannot express), its actuators fill in motors without ranges, and a
declaration that contradicts the file (other limits for a motor, another gravity) is an error.
The spec's values are checked exactly as a robot file's: it is turned into a ``<pmsing>`` element and
read by the same parser.
"""

from __future__ import annotations

import os
from typing import Any
from xml.etree.ElementTree import Element, SubElement

import numpy as np

from ..files import read_text_bounded
from ..yaml_input import load_yaml
from .exceptions import RobotFileFormatError, RobotFileNotFoundError
from .mjcf_file import AGREEMENT  # the tolerance under which a spec's numbers equal the model's own
from .robot_file import (
    RobotDeclarations,
    RobotFile,
    parse_declarations,
    parse_robot_text,
    parse_task_spec,
    read_urdf_text,
)
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits

SPEC_KEYS = ("model", "task", "closures", "actuators", "gravity", "home")
MAX_SPEC_BYTES = 1 << 18
CLOSURE_KEYS = ("name", "type", "link_a", "link_b", "xyz_a", "rpy_a", "xyz_b", "rpy_b", "damping",
                "joints_in_series")


def is_robot_spec(path: str) -> bool:
    """A ``.yaml``/``.yml`` file (other than a Gepetto ``robot.yaml``) whose top level has ``model:``."""
    if os.path.splitext(path)[1].lower() not in (".yaml", ".yml") or os.path.basename(path) == "robot.yaml":
        return False
    try:
        with open(path, "rb") as stream:
            head = stream.read(MAX_SPEC_BYTES).decode("utf-8", "replace")
    except OSError:
        return False
    return any(line.startswith("model:") for line in head.splitlines())


def _text(value: Any, where: str) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise RobotFileFormatError(f"{where}: expected a name or a number, got {type(value).__name__}")
    return str(value)


def _numbers(value: Any, where: str) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return repr(float(value))
    if not isinstance(value, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        raise RobotFileFormatError(f"{where}: expected a list of numbers")
    return " ".join(repr(float(v)) for v in value)


def _declarations_element(document: dict, where: str, need_task: bool = True) -> Element:
    """The spec as a ``<pmsing>`` element (read by :func:`parse_declarations`)."""
    block = Element("pmsing", {"version": "1"})
    task = document.get("task")
    if task is not None:
        if isinstance(task, str):
            declared = parse_task_spec(task)
            attrs = {"frame": declared.frame, "type": declared.type}
            if declared.axes:
                attrs["axes"] = " ".join(declared.axes)
        elif isinstance(task, dict):
            attrs = {k: (" ".join(_text(a, f"{where} task axes") for a in v) if k == "axes" and isinstance(v, list)
                         else _text(v, f"{where} task {k}")) for k, v in task.items()}
        else:
            raise RobotFileFormatError(f"{where}: task must be FRAME[:AXES] or a mapping")
        SubElement(block, "task", attrs)
    elif need_task:
        raise RobotFileFormatError(f"{where}: a task is required, e.g. 'task: ee:x,y'")
    for k, closure in enumerate(document.get("closures", []) or []):
        if not isinstance(closure, dict) or set(closure) - set(CLOSURE_KEYS):
            raise RobotFileFormatError(f"{where}: closures[{k}] must be a mapping with keys among {', '.join(CLOSURE_KEYS)}")
        attrs = {key: (_numbers(v, f"{where} closures[{k}].{key}") if key.startswith(("xyz", "rpy")) else
                       _text(v, f"{where} closures[{k}].{key}")) for key, v in closure.items()}
        SubElement(block, "closure", attrs)
    for k, actuator in enumerate(document.get("actuators", []) or []):
        if not isinstance(actuator, dict) or set(actuator) - {"joint", "min", "max"}:
            raise RobotFileFormatError(f"{where}: actuators[{k}] must be a mapping with joint, min, max")
        SubElement(block, "actuator", {key: _text(v, f"{where} actuators[{k}].{key}") for key, v in actuator.items()})
    if document.get("gravity") is not None:
        SubElement(block, "gravity", {"xyz": _numbers(document["gravity"], f"{where} gravity")})
    home = document.get("home")
    if home is not None:
        if not isinstance(home, dict) or set(home) - {"x", "seeds"}:
            raise RobotFileFormatError(f"{where}: home must be a mapping with x and/or seeds")
        element = SubElement(block, "home", {"x": _numbers(home["x"], f"{where} home.x")} if "x" in home else {})
        seeds = home.get("seeds", {}) or {}
        if not isinstance(seeds, dict):
            raise RobotFileFormatError(f"{where}: home.seeds must map joint names to positions")
        for joint, position in seeds.items():
            SubElement(element, "seed", {"joint": _text(joint, f"{where} home.seeds"),
                                         "position": _numbers(position, f"{where} home.seeds.{joint}")})
    return block


def _model_path(document: dict, folder: str, where: str) -> str:
    model = document.get("model")
    if not isinstance(model, str) or not model or os.path.isabs(model) or "://" in model:
        raise RobotFileFormatError(f"{where}: model must be a relative file name beside the spec")
    base = os.path.realpath(folder)
    resolved = os.path.realpath(os.path.join(base, model))
    if os.path.commonpath([resolved, base]) != base:
        raise RobotFileFormatError(f"{where}: model {model!r} points outside the spec's directory")
    return resolved


def load_robot_spec(path: str | os.PathLike[str], limits: ResourceLimits = DEFAULT_LIMITS) -> RobotFile:
    """Read a robot spec and the model it names (see the module docstring)."""
    where = os.fspath(path)
    text = read_text_bounded(where, MAX_SPEC_BYTES, "robot spec", RobotFileNotFoundError, RobotFileFormatError)
    document = load_yaml(text, where, RobotFileFormatError)
    if not isinstance(document, dict):
        raise RobotFileFormatError(f"{where}: expected a mapping with model, task, closures, actuators, ...")
    unknown = sorted(set(document) - set(SPEC_KEYS))
    if unknown:
        raise RobotFileFormatError(f"{where}: unknown key {unknown[0]!r} (accepted: {', '.join(SPEC_KEYS)})")
    model = _model_path(document, os.path.dirname(os.path.abspath(where)), where)
    extension = os.path.splitext(model)[1].lower()
    if extension in (".xml", ".mjcf"):
        return _mjcf_with_spec(model, document, where, limits)
    if extension != ".urdf":
        raise RobotFileFormatError(f"{where}: model {os.path.basename(model)!r} is neither a URDF (.urdf) nor an "
                                   "MJCF (.xml) file")
    tree = read_urdf_text(model, limits)
    root, tree = parse_robot_text(tree, model, limits)
    if root.find("pmsing") is not None:
        raise RobotFileFormatError(f"{where}: {os.path.basename(model)} has its own <pmsing> block; load it directly "
                                   "or remove the block")
    holder = Element("robot")
    holder.append(_declarations_element(document, where))
    try:
        declarations = parse_declarations(holder)
    except RobotFileFormatError as exc:
        raise RobotFileFormatError(f"{where}: {exc}") from None
    return RobotFile(path=model, urdf_text=tree, declarations=declarations, format="spec+urdf")


def _mjcf_with_spec(model: str, document: dict, where: str, limits: ResourceLimits) -> RobotFile:
    import dataclasses

    from .mjcf_file import load_mjcf_file

    holder = Element("robot")
    block = _declarations_element(document, where)
    holder.append(block)
    if block.find("actuator") is None:  # the MJCF motors may be all there is
        SubElement(block, "actuator", {"joint": "__placeholder__", "min": "-1", "max": "1"})
    try:
        spec = parse_declarations(holder)
    except RobotFileFormatError as exc:
        raise RobotFileFormatError(f"{where}: {exc}") from None
    spec_actuators = [a for a in spec.actuators if a.joint != "__placeholder__"]
    base = load_mjcf_file(model, spec.task, spec_actuators, limits, declared_in=where)
    if "gravity" in document and not np.allclose(spec.gravity, base.declarations.gravity, rtol=AGREEMENT, atol=0):
        raise RobotFileFormatError(f"{where}: gravity {list(spec.gravity)} contradicts the MJCF file's "
                                   f"{list(base.declarations.gravity)}")
    declarations = RobotDeclarations(task=spec.task, closures=base.declarations.closures + spec.closures,
                                     actuators=base.declarations.actuators, gravity=base.declarations.gravity,
                                     home_x=spec.home_x, home_seed=spec.home_seed)
    return dataclasses.replace(base, declarations=declarations, format="spec+mjcf")
