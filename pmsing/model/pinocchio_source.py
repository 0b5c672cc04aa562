"""Robots handed over as a Pinocchio model (``ClosedChainRobot.from_pinocchio``) and the checks every
model gets that does not come from pmsing's own URDF reader.

A model built elsewhere — by Pinocchio's MJCF or SDF readers, by the Gepetto toolbox's loaders, by
hand — is checked like a robot file: size, finite and physical inertias (mass ≥ 0, inertia positive
semi-definite and satisfying the triangle inequality), ordered joint limits, finite gravity within
bounds. Its constraint models become pmsing closures through frames added at their placements
(``{name}_a`` on joint 1, ``{name}_b`` on joint 2), so one closure code path serves every source.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Sequence

import numpy as np
import pinocchio as pin

from .exceptions import RobotFileFormatError, UnknownJointError
from .robot_file import (
    MAX_DECLARED_MAGNITUDE,
    MAX_GRAVITY,
    ActuatorDeclaration,
    ClosureDeclaration,
    RobotDeclarations,
    RobotFile,
    TaskDeclaration,
    parse_task_spec,
)
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits

#: Relative tolerance of the inertia checks (eigenvalues, triangle inequality).
INERTIA_TOLERANCE = 1e-9


def check_model(model: pin.Model, where: str, limits: ResourceLimits = DEFAULT_LIMITS) -> None:
    """Refuse a Pinocchio model that would make every answer wrong; errors name the body or joint."""
    if model.njoints - 1 > limits.max_joints:
        raise RobotFileFormatError(f"{where}: {model.njoints - 1} joints exceed the limit of {limits.max_joints}")
    for j in range(1, model.njoints):
        name = model.names[j]
        inertia = model.inertias[j]
        mass, lever, tensor = float(inertia.mass), np.asarray(inertia.lever), np.asarray(inertia.inertia)
        if not (math.isfinite(mass) and np.all(np.isfinite(lever)) and np.all(np.isfinite(tensor))):
            raise RobotFileFormatError(f"{where}: the body of joint {name!r} has a non-finite mass, centre or inertia")
        if mass < 0 or mass > MAX_DECLARED_MAGNITUDE or np.max(np.abs(lever)) > MAX_DECLARED_MAGNITUDE:
            raise RobotFileFormatError(f"{where}: the body of joint {name!r} has mass {mass:g} (must be in [0, 1e9])")
        eigenvalues = np.linalg.eigvalsh(0.5 * (tensor + tensor.T))
        scale = max(float(np.max(np.abs(eigenvalues))), 1e-300)
        if eigenvalues[0] < -INERTIA_TOLERANCE * scale or \
                eigenvalues[2] > eigenvalues[0] + eigenvalues[1] + INERTIA_TOLERANCE * scale:
            raise RobotFileFormatError(f"{where}: the body of joint {name!r} has an inertia that is not physical "
                                       f"(principal moments {np.round(eigenvalues, 9).tolist()})")
    lower, upper = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    bad = np.flatnonzero(np.isnan(lower) | np.isnan(upper) | (lower > upper))
    if bad.size:
        raise RobotFileFormatError(f"{where}: joint position limits are NaN or reversed at coordinate {int(bad[0])}")
    gravity = np.asarray(model.gravity.linear)
    if not np.all(np.isfinite(gravity)) or np.linalg.norm(gravity) > MAX_GRAVITY:
        raise RobotFileFormatError(f"{where}: gravity {gravity.tolist()} is not finite or exceeds {MAX_GRAVITY:g} m/s²")


def _limits_for(actuated: Sequence[str], limits, where: str) -> list[ActuatorDeclaration]:
    if limits is None:
        raise RobotFileFormatError(f"{where}: actuator limits are required (joint: (min, max) in N or N·m)")
    if isinstance(limits, Mapping):
        missing = [j for j in actuated if j not in limits]
        if missing:
            raise RobotFileFormatError(f"{where}: no limits for actuated joint {missing[0]!r}")
        pairs = [limits[j] for j in actuated]
    else:
        pairs = list(limits)
        if len(pairs) != len(actuated):
            raise RobotFileFormatError(f"{where}: {len(pairs)} limit pairs for {len(actuated)} actuated joints")
    out = []
    for joint, pair in zip(actuated, pairs):
        try:
            low, high = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise RobotFileFormatError(f"{where}: limits of {joint!r} must be a (min, max) pair of numbers") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high) or \
                max(abs(low), abs(high)) > MAX_DECLARED_MAGNITUDE:
            raise RobotFileFormatError(f"{where}: limits of {joint!r} must be finite with min < max, got ({low}, {high})")
        out.append(ActuatorDeclaration(joint=str(joint), force_min=low, force_max=high))
    return out


def _add_frame(model: pin.Model, name: str, joint_id: int, placement: pin.SE3) -> str:
    parent_frame = model.getFrameId(model.names[joint_id]) if joint_id > 0 else 0
    model.addFrame(pin.Frame(name, joint_id, parent_frame, placement, pin.FrameType.OP_FRAME))
    return name


def closures_from_constraints(model: pin.Model, constraint_models: Sequence, where: str
                              ) -> list[ClosureDeclaration]:
    """Closure declarations for Pinocchio constraint models; adds their frames to ``model``."""
    closures = []
    used = {f.name for f in model.frames}
    for k, c in enumerate(constraint_models):
        if isinstance(c, ClosureDeclaration):
            closures.append(c)
            continue
        if hasattr(c, "type"):  # RigidConstraintModel
            kind = {pin.ContactType.CONTACT_3D: "point", pin.ContactType.CONTACT_6D: "frame"}.get(c.type)
        else:  # PointAnchorConstraintModel / FrameAnchorConstraintModel (Pinocchio 4)
            kind = {"PointAnchorConstraintModel": "point", "FrameAnchorConstraintModel": "frame"}.get(
                type(c).__name__)
        if kind is None:
            raise RobotFileFormatError(f"{where}: constraint #{k + 1} ({type(c).__name__}) is neither a point nor a "
                                       "frame constraint")
        for j in (c.joint1_id, c.joint2_id):
            if not 0 <= j < model.njoints:
                raise RobotFileFormatError(f"{where}: constraint #{k + 1} names joint index {j}, not in the model")
        base = (getattr(c, "name", "") or f"closure_{k + 1}").replace("/", "_")
        name = base
        while f"{name}_a" in used or f"{name}_b" in used:
            name = f"{name}_"
        used |= {f"{name}_a", f"{name}_b"}
        frame_a = _add_frame(model, f"{name}_a", c.joint1_id, c.joint1_placement)
        frame_b = _add_frame(model, f"{name}_b", c.joint2_id, c.joint2_placement)
        closures.append(ClosureDeclaration(name=name, type=kind, link_a=frame_a, link_b=frame_b))
    return closures


def robot_file_from_pinocchio(model: pin.Model, constraint_models: Sequence = (), actuated_joints: Sequence[str] = (),
                              limits=None, task=None, *, gravity: Optional[Sequence[float]] = None,
                              home_x: Optional[Sequence[float]] = None, home_seed: Optional[dict] = None,
                              visual_model: Optional[pin.GeometryModel] = None, name: Optional[str] = None,
                              resource_limits: ResourceLimits = DEFAULT_LIMITS, source_format: str = "pinocchio",
                              where: Optional[str] = None) -> RobotFile:
    """The :class:`RobotFile` of a Pinocchio model (see ``ClosedChainRobot.from_pinocchio``); ``where``
    names the source in error messages."""
    where = where or f"<pinocchio model {name or model.name or 'unnamed'}>"
    if not isinstance(model, pin.Model):
        raise RobotFileFormatError(f"{where}: expected a pinocchio.Model, got {type(model).__name__}")
    prepared = pin.Model(model)
    if name:
        prepared.name = str(name)
    if gravity is not None:
        prepared.gravity.linear = np.asarray(gravity, dtype=float).reshape(3)
    check_model(prepared, where, resource_limits)
    for joint in actuated_joints:
        if not prepared.existJointName(str(joint)):
            raise UnknownJointError(f"{where}: actuated joint {joint!r} is not in the model")
    actuators = _limits_for([str(j) for j in actuated_joints], limits, where)
    if not actuators:
        raise RobotFileFormatError(f"{where}: no actuated joints given")
    if task is None:
        raise RobotFileFormatError(f"{where}: a task is required, e.g. 'ee:x,y' or 'platform:se3'")
    declaration = task if isinstance(task, TaskDeclaration) else parse_task_spec(task)
    closures = closures_from_constraints(prepared, constraint_models, where)
    declarations = RobotDeclarations(
        task=declaration, closures=tuple(closures), actuators=tuple(actuators),
        gravity=tuple(float(g) for g in prepared.gravity.linear),
        home_x=None if home_x is None else tuple(float(v) for v in home_x),
        home_seed={str(k): float(v) for k, v in (home_seed or {}).items()})
    visual = None if visual_model is None else pin.GeometryModel(visual_model)
    return RobotFile(path=where, urdf_text="", declarations=declarations,
                     model_builder=lambda: pin.Model(prepared),
                     visual_builder=None if visual is None else (lambda _model: pin.GeometryModel(visual)),
                     format=source_format)
