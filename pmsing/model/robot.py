"""A closed-chain robot: Pinocchio tree + loop closures + actuators + task coordinates."""

from __future__ import annotations

import os
from typing import Callable, Optional, Sequence

import numpy as np
import pinocchio as pin

from ..linalg import independent_rows
from . import example_robots, kinematics
from .closures import LoopClosure
from .exceptions import (
    DegreeOfFreedomError,
    RobotFileFormatError,
    UnknownFrameError,
    UnknownJointError,
    WorkspaceError,
)
from .kinematics import JOINT_LIMIT_SLACK
from .robot_file import ClosureDeclaration, RobotFile, load_open_chain_file, load_robot_file
from .urdf_checks import DEFAULT_LIMITS, ResourceLimits, captured_stderr
from .task_dynamics import RANK_TOLERANCE, TaskDynamics, joint_space_dynamics, joint_space_selection, task_dynamics
from .task_space import JointTask, SE2Task, SE3Task, TaskSpace, TranslationTask

#: Random configurations sampled for the closures' generic rank, and the sampler's fixed seed.
GENERIC_SAMPLES = 8
GENERIC_SEED = 20261215

#: Joint position limits at or beyond this magnitude (m or rad) mean "unlimited".
NO_LIMIT = 1e10

#: Joint types (Pinocchio short names) that may carry an actuator.
_ONE_DOF_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
                   "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


class ClosedChainRobot:
    """A non-redundant closed-chain (or open-chain) manipulator in task coordinates.

    Use :meth:`from_file` to load a robot file. The main services:

    * :meth:`configuration` — inverse kinematics x → tree configuration q (warm-started);
    * :meth:`active_coordinates` — q_a(x);
    * :meth:`task_coordinates` — forward kinematics q_a → x from a seed;
    * :meth:`dynamics` — M(x), b(x, ẋ), J(x) with M ẍ + b = J τ (see :mod:`.task_dynamics`).

    The object keeps one Pinocchio ``Data`` and the last configuration as the warm start, so it is
    not thread-safe; use :meth:`copy` for one instance per thread.
    """

    def __init__(self, robot_file: RobotFile) -> None:
        self.robot_file = robot_file
        self.name = ""
        declarations = robot_file.declarations
        if robot_file.model_builder is not None:
            self.model = robot_file.model_builder()
        else:
            capture = captured_stderr()
            try:
                with capture:
                    self.model = pin.buildModelFromXML(robot_file.urdf_text)
            except Exception as exc:  # Pinocchio raises plain ValueError/RuntimeError
                detail = " ".join((str(exc) or capture.text).split())[:300]
                raise RobotFileFormatError(f"{robot_file.path}: not a valid URDF tree ({detail})") from None
        self.name = self.model.name
        self.model.gravity.linear = np.asarray(declarations.gravity, dtype=float)

        self.actuated_joints = tuple(a.joint for a in declarations.actuators)
        self.force_min = np.array([a.force_min for a in declarations.actuators])
        self.force_max = np.array([a.force_max for a in declarations.actuators])
        joint_ids = [self._one_dof_joint(name) for name in self.actuated_joints]
        self.active_idx_q = np.array([self.model.joints[j].idx_q for j in joint_ids], dtype=int)
        self.active_idx_v = np.array([self.model.joints[j].idx_v for j in joint_ids], dtype=int)
        self.active_selection = np.zeros((len(joint_ids), self.model.nv))
        self.active_selection[np.arange(len(joint_ids)), self.active_idx_v] = 1.0

        self.closures = tuple(self._closure(c) for c in declarations.closures)
        self.task = self._task()
        rows = sum(c.rows for c in self.closures)
        if not self.model.nv - rows <= self.task.dim <= self.model.nv:  # cheap bound before any allocation
            raise DegreeOfFreedomError(
                f"{robot_file.path}: tree DOF {self.model.nv} minus at most {rows} closure rows leaves "
                f"{max(self.model.nv - rows, 0)} or more, but the task has {self.task.dim} coordinates")
        self.data = self.model.createData()
        self.zero_v = np.zeros(self.model.nv)
        lower = np.tril_indices(self.model.nv, -1)
        #: Flat indices of M's strict lower triangle and of its mirror (crba fills the upper one).
        self.lower_flat = lower[0] * self.model.nv + lower[1]
        self.upper_flat = lower[1] * self.model.nv + lower[0]
        #: Largest closure residual (m, rad) at the last kinematics solution.
        self.last_closure_residual = 0.0
        self._limited_q, self._lower, self._upper = self._limited_joints()
        self._lower_slack, self._upper_slack = self._lower - JOINT_LIMIT_SLACK, self._upper + JOINT_LIMIT_SLACK
        # The same bounds as Python floats: the per-configuration test runs on a handful of joints.
        self._limit_triples = list(zip(self._limited_q.tolist(), self._lower_slack.tolist(), self._upper_slack.tolist()))
        #: Rows of the closure Jacobian chosen as independent (set at load; see kinematics).
        self.independent_rows: Optional[np.ndarray] = None
        self.independent_index: slice | np.ndarray | None = None

        seed = pin.neutral(self.model)
        for joint_name, position in declarations.home_seed.items():
            if isinstance(position, (tuple, list)):  # a multi-DOF joint's configuration (a free joint's pose)
                if not self.model.existJointName(joint_name):
                    raise UnknownJointError(f"{robot_file.path}: seeded joint {joint_name!r} is not in the tree")
                joint = self.model.joints[self.model.getJointId(joint_name)]
                if len(position) != joint.nq:
                    raise RobotFileFormatError(f"{robot_file.path}: seed of {joint_name!r} has {len(position)} "
                                               f"numbers, the joint {joint.nq}")
                seed[joint.idx_q:joint.idx_q + joint.nq] = np.asarray(position, dtype=float)
                continue
            joint_id = self._one_dof_joint(joint_name, purpose="seeded")
            seed[self.model.joints[joint_id].idx_q] = position
        if robot_file.home_configuration is not None:
            if len(robot_file.home_configuration) != self.model.nq:
                raise RobotFileFormatError(f"{robot_file.path}: the home configuration has "
                                           f"{len(robot_file.home_configuration)} numbers, the tree {self.model.nq}")
            seed = np.array(robot_file.home_configuration, dtype=float)
        self._degenerate_seed: Optional[tuple[int, int]] = None
        self._set_independent_rows(self._check_degrees_of_freedom(seed, at_seed=True))
        try:
            if declarations.home_x is not None:
                self.home_x = self.task.parse(declarations.home_x, "<home> x")
                self.home_q = kinematics.inverse_kinematics(self, self.home_x, seed)
            else:
                self.home_q = self._close_loops(seed)
                pin.framesForwardKinematics(self.model, self.data, self.home_q)
                self.home_x = self.task.coordinates(self.data, self.home_q)
        except WorkspaceError as exc:
            if self._degenerate_seed is None:
                raise
            rank, generic = self._degenerate_seed
            raise WorkspaceError(f"{exc}; the seed configuration is degenerate (closure rank {rank}, {generic} "
                                 "generically): give <seed> values in <home>") from None
        self._set_independent_rows(self._check_degrees_of_freedom(self.home_q))
        all_rows = np.arange(sum(c.rows for c in self.closures))
        #: Closure rows left out of the square solves (checked against Φ at every evaluation).
        self.redundant_rows = np.setdiff1d(all_rows, self.independent_rows)
        self.redundant_index = _contiguous(self.redundant_rows)
        #: Φ of an open chain in joint coordinates (its dynamics need no kinematics), else None.
        self._joint_phi = joint_space_selection(self)
        self.reset_warm_start()

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_file(cls, path: str | os.PathLike[str], limits: ResourceLimits = DEFAULT_LIMITS) -> "ClosedChainRobot":
        """Load a robot file (URDF + ``<pmsing>`` declarations); see :mod:`.robot_file`."""
        return cls(load_robot_file(path, limits))

    @classmethod
    def from_pinocchio(cls, model: "pin.Model", constraint_models: Sequence = (), actuated_joints: Sequence[str] = (),
                       limits=None, task=None, *, gravity: Optional[Sequence[float]] = None,
                       home_x: Optional[Sequence[float]] = None, home_seed: Optional[dict] = None,
                       visual_model: Optional["pin.GeometryModel"] = None, name: Optional[str] = None,
                       resource_limits: ResourceLimits = DEFAULT_LIMITS) -> "ClosedChainRobot":
        """A closed chain from a Pinocchio model you already have (e.g. from the Gepetto
        toolbox-parallel-robots loaders), with the same checks as a robot file.

        ``constraint_models``: Pinocchio ``RigidConstraintModel`` (3-D contact → point closure, 6-D →
        frame closure), ``PointAnchorConstraintModel`` / ``FrameAnchorConstraintModel``, or pmsing
        :class:`~pmsing.model.robot_file.ClosureDeclaration` (for ``revolute`` closures between named
        frames). ``limits``: {joint: (min, max)} or (min, max) pairs in the order of
        ``actuated_joints`` (N or N·m). ``task``: ``"FRAME[:AXES]"`` (see :func:`parse_task_spec`) or a
        :class:`TaskDeclaration`. ``gravity`` defaults to the model's. The model is copied; yours is
        not modified. See :mod:`.pinocchio_source`."""
        from .pinocchio_source import robot_file_from_pinocchio

        return cls(robot_file_from_pinocchio(model, constraint_models, actuated_joints, limits, task, gravity=gravity,
                                             home_x=home_x, home_seed=home_seed, visual_model=visual_model, name=name,
                                             resource_limits=resource_limits))

    def visual_geometry(self) -> "pin.GeometryModel":
        """The robot's visual geometry (an empty model when its source has none)."""
        if self.robot_file.visual_builder is not None:
            return self.robot_file.visual_builder(self.model)
        if not self.robot_file.urdf_text:
            return pin.GeometryModel()
        import defusedxml.ElementTree as safe_et

        from .urdf_checks import check_mesh_file

        # Every mesh is checked (size, Collada textures, safe XML) before Pinocchio's loader reads it;
        # the filenames were confined and made absolute when the robot file was read.
        for mesh in safe_et.fromstring(self.robot_file.urdf_text).iter("mesh"):
            check_mesh_file(mesh.get("filename", ""))
        with captured_stderr():
            return pin.buildGeomFromUrdfString(self.model, self.robot_file.urdf_text, pin.GeometryType.VISUAL)

    def assembly_modes(self, x: Optional[Sequence[float]] = None) -> list:
        """The closed configurations at x (default: home), found by multi-start Newton; see
        :mod:`.assembly_modes`."""
        from .assembly_modes import find_assembly_modes

        return find_assembly_modes(self, x)

    def with_mode(self, index: int) -> "ClosedChainRobot":
        """This robot with assembly mode ``index`` (of :meth:`assembly_modes` at home) as its home."""
        import dataclasses

        modes = self.assembly_modes()
        if not isinstance(index, int) or not 0 <= index < len(modes):
            raise WorkspaceError(f"{self.robot_file.path}: assembly mode {index} does not exist; the home pose has "
                                 f"{len(modes)} (0 to {len(modes) - 1}, see pmsing inspect --modes)")
        source = dataclasses.replace(self.robot_file, home_configuration=tuple(float(v) for v in modes[index].q))
        return ClosedChainRobot(source)

    def copy(self) -> "ClosedChainRobot":
        """An independent instance (own Pinocchio data and warm start)."""
        return ClosedChainRobot(self.robot_file)

    def __repr__(self) -> str:
        return (
            f"ClosedChainRobot({self.name!r}, task={self.task!r}, closures={len(self.closures)}, "
            f"actuators={list(self.actuated_joints)}, nv_tree={self.model.nv})"
        )

    def _one_dof_joint(self, name: str, purpose: str = "actuated") -> int:
        if not self.model.existJointName(name):
            raise UnknownJointError(f"{self.robot_file.path}: {purpose} joint {name!r} is not in the URDF tree")
        joint_id = self.model.getJointId(name)
        if self.model.joints[joint_id].shortname() not in _ONE_DOF_JOINTS:
            raise UnknownJointError(
                f"{self.robot_file.path}: {purpose} joint {name!r} is not a revolute or prismatic joint"
            )
        return joint_id

    def body_joint(self, link: str) -> int:
        """The joint whose rigid body is ``link`` (its inertia in ``model.inertias``).

        Raises :class:`UnknownFrameError` for an unknown link, one fixed to the world (no dynamics) or
        one fused by a fixed joint into another link's body (name that joint's child link instead:
        the body is one rigid body to Pinocchio)."""
        model = self.model
        for frame in model.frames:
            if frame.type == pin.BODY and frame.name == link:
                if frame.parentJoint == 0:
                    raise UnknownFrameError(f"link {link!r} of {self.name} is fixed to the world (no dynamics)")
                if model.frames[frame.parentFrame].type != pin.JOINT:
                    owner = model.names[frame.parentJoint]
                    raise UnknownFrameError(
                        f"link {link!r} of {self.name} is fixed to the body of joint {owner!r}; name that "
                        "joint's child link (the scale applies to the whole rigid body)")
                return int(frame.parentJoint)
        raise UnknownFrameError(f"{self.name} has no link {link!r}")

    def _frame(self, name: str, what: str) -> int:
        if not self.model.existFrame(name):
            raise UnknownFrameError(f"{self.robot_file.path}: {what} names {name!r}, which is no link or frame")
        return self.model.getFrameId(name)

    def _offset_frame(self, link: str, xyz: Sequence[float], rpy: Sequence[float], name: str, what: str) -> int:
        frame_id = self._frame(link, what)
        if not np.any(xyz) and not np.any(rpy):
            return frame_id
        parent = self.model.frames[frame_id]
        offset = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.asarray(xyz, dtype=float))
        frame = pin.Frame(name, parent.parentJoint, frame_id, parent.placement * offset, pin.FrameType.OP_FRAME)
        return self.model.addFrame(frame)

    def _closure(self, c: ClosureDeclaration) -> LoopClosure:
        what = f"closure {c.name!r}"
        frame_a = self._offset_frame(c.link_a, c.xyz_a, c.rpy_a, f"{c.name}_a", what)
        frame_b = self._offset_frame(c.link_b, c.xyz_b, c.rpy_b, f"{c.name}_b", what)
        return LoopClosure(c.name, c.type, frame_a, frame_b, self.model, c.damping, c.joints_in_series)

    def _task(self) -> TaskSpace:
        declaration = self.robot_file.declarations.task
        if declaration.type == "joints":
            return JointTask(self.actuated_joints, self.active_idx_q, self.active_idx_v, self.model.nv)
        frame_id = self._frame(declaration.frame, "<task>" if self.robot_file.format == "urdf" else "--task")
        if declaration.type == "se3":
            return SE3Task(frame_id, declaration.frame)
        if declaration.type == "se2":
            return SE2Task(frame_id, declaration.frame)
        return TranslationTask(frame_id, declaration.frame, declaration.axes)

    def _closure_rank(self, q: np.ndarray) -> tuple[int, np.ndarray]:
        """Rank of the closure Jacobian K at q and its independent rows (column-pivoted QR of Kᵀ)."""
        if not self.closures:
            return 0, np.zeros(0, dtype=int)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        K = np.vstack([c.jacobian(self.model, self.data) for c in self.closures])
        return independent_rows(K, RANK_TOLERANCE)

    def _generic_rank(self) -> tuple[int, np.ndarray]:
        """Closure rank at generic configurations: the largest over ``GENERIC_SAMPLES`` random ones,
        with its rows. A seed whose rank is lower — a 5-bar with every link along +x — is degenerate,
        not the mechanism. The draws are reproducible (fixed seed): a tangent step in [−π, π] per
        coordinate from the neutral configuration, limited joints uniform within their limits."""
        rng = np.random.default_rng(GENERIC_SEED)
        neutral = pin.neutral(self.model)
        best = (-1, np.zeros(0, dtype=int))
        for _ in range(GENERIC_SAMPLES):
            q = pin.integrate(self.model, neutral, rng.uniform(-np.pi, np.pi, self.model.nv))
            q[self._limited_q] = rng.uniform(self._lower, self._upper)
            rank, rows = self._closure_rank(q)
            if rank > best[0]:
                best = (rank, rows)
        return best

    def _check_degrees_of_freedom(self, q: np.ndarray, at_seed: bool = False) -> np.ndarray:
        """Check tree DOF − rank K = task dimension; return independent rows of K.

        The rank comes from a column-pivoted QR of Kᵀ (rank-revealing): its pivots are the rows of K
        that span its row space, used by the kinematics' and dynamics' fast square solves. The
        mechanism's rank is the generic one (:meth:`_generic_rank`): at the seed (``at_seed``) a lower
        rank only means the seed is degenerate, and the rows are then taken at a generic configuration;
        at the home configuration a lower rank is a constraint singularity there, and an error.
        """
        rank, rows = self._closure_rank(q)
        if self.model.nv - rank != self.task.dim and self.closures:
            generic, generic_rows = self._generic_rank()
            if generic > rank:
                if not at_seed:
                    raise DegreeOfFreedomError(
                        f"{self.robot_file.path}: the closures lose rank at the home configuration ({rank} "
                        f"independent rows, {generic} generically): home is a constraint singularity")
                self._degenerate_seed = (rank, generic)
                rank, rows = generic, generic_rows
        dof = self.model.nv - rank
        if dof != self.task.dim:
            raise DegreeOfFreedomError(
                f"{self.robot_file.path}: tree DOF {self.model.nv} minus {rank} independent closure rows "
                f"= {dof}, but the task has {self.task.dim} coordinates"
            )
        return rows

    def _close_loops(self, seed: np.ndarray) -> np.ndarray:
        """A configuration near the seed satisfying the closures alone (minimum-norm Newton steps)."""
        empty = np.zeros((0, self.model.nv))
        return kinematics.newton_solve(
            self, seed, lambda q: np.zeros(0), lambda: empty, lambda: f"{self.robot_file.path}: closing the loops"
        )

    # -- properties ---------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        """Task dimension n."""
        return self.task.dim

    @property
    def n_actuators(self) -> int:
        return len(self.actuated_joints)

    @property
    def joint_space(self) -> bool:
        """An open chain whose task coordinates are its joints: q = x, no kinematics to solve, so its
        dynamics at a state depend on that state alone (no warm start)."""
        return self._joint_phi is not None

    def joint_selection(self) -> tuple[np.ndarray, np.ndarray]:
        """(Φ, J) of an open chain in joint coordinates: the constant selection q̇ = Φ ẋ and
        J = (S_a Φ)ᵀ, the arrays :meth:`dynamics` computes there (read-only, made once per Φ and
        set of actuated joints)."""
        phi, active = self._joint_phi, self.active_idx_v
        known = self.__dict__.get("_joint_selection")
        if known is None or known[0] is not phi or known[1] is not active:
            J = phi[active].T
            J.flags.writeable = False
            known = self._joint_selection = (phi, active, J)
        return phi, known[2]

    def actuator_unit(self, joint: str) -> str:
        """Unit of the actuator force of a joint: "N" (prismatic) or "N·m" (revolute)."""
        shortname = self.model.joints[self.model.getJointId(joint)].shortname()
        return "N" if shortname.startswith("JointModelP") else "N·m"  # PX, PY, PZ, PrismaticUnaligned

    def _limited_joints(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Configuration indices and URDF limits of the one-DOF joints that have limits."""
        idx, lower, upper = [], [], []
        for joint_id in range(1, self.model.njoints):
            joint = self.model.joints[joint_id]
            if joint.shortname() in _ONE_DOF_JOINTS:
                lo, hi = self.model.lowerPositionLimit[joint.idx_q], self.model.upperPositionLimit[joint.idx_q]
                # Pinocchio marks "no limit" with ±max float (hand-built models): not a limit.
                if lo < hi and max(abs(lo), abs(hi)) < NO_LIMIT:
                    idx.append(joint.idx_q)
                    lower.append(lo)
                    upper.append(hi)
        return np.array(idx, dtype=int), np.array(lower), np.array(upper)

    def _set_independent_rows(self, rows: Optional[np.ndarray]) -> None:
        self.independent_rows = rows
        #: The row sets as indices for K[...] and γ[...]: a slice where the rows are contiguous (basic
        #: indexing costs a fifth of an index array's, and these run per configuration).
        self.independent_index = None if rows is None else _contiguous(rows)

    def check_joint_limits(self, q: np.ndarray, what: Callable[[], str]) -> None:
        """Raise :class:`WorkspaceError` naming the first one-DOF joint outside its URDF limits."""
        q_list = q.tolist()
        if all(lo <= q_list[i] <= hi or q_list[i] != q_list[i] for i, lo, hi in self._limit_triples):
            return  # (a nan passes here as in the array test below; the residual check rejects it)
        values = q[self._limited_q]
        outside = (values < self._lower_slack) | (values > self._upper_slack)
        if outside.any():
            k = int(np.argmax(outside))
            joint_id = next(j for j in range(1, self.model.njoints)
                            if self.model.joints[j].idx_q == self._limited_q[k] and self.model.joints[j].nq == 1)
            raise WorkspaceError(
                f"{what()}: joint {self.model.names[joint_id]!r} at {values[k]:.6g} is outside its limits "
                f"[{self._lower[k]:.6g}, {self._upper[k]:.6g}]"
            )

    # -- kinematics ---------------------------------------------------------------------------
    def configuration(self, x: Sequence[float], q_seed: Optional[np.ndarray] = None) -> np.ndarray:
        """Closed tree configuration at task coordinates x, on the branch of q_seed.

        Without a seed, the last solution (or the home configuration) is the warm start.
        """
        x = np.asarray(x, dtype=float)
        step_inverse = None
        if q_seed is not None:
            seed = q_seed
        elif self._warm_phi is not None:
            seed, step_inverse = self.predicted_configuration(x)
        else:
            seed = self._q_warm
        q = kinematics.inverse_kinematics(self, x, seed, step_inverse)
        self._q_warm, self._warm_x, self._warm_phi, self._warm_inverse = q, x, None, None
        return q

    def predicted_configuration(self, x: np.ndarray) -> tuple[np.ndarray, Optional[np.ndarray]]:
        """(seed, Newton matrix) for x from the last state the dynamics left (``_warm_*``, Φ set).

        Predictor q ⊕ (Φ Δx + ½ λ² q̈_d) with Δx = x ⊖ x_prev ≈ λ ẋ_prev: second order along the last
        velocity (q(λ) on the line x_prev + λ ẋ_prev has q′ = Φ ẋ, q″ = q̈_d); the last [K_sel; J_x]⁻¹
        then gives a chord step: one step, no factorisation, for a nearby x.
        """
        dx = self.task.difference(self._warm_x, x)
        tangent = self._warm_phi.dot(dx)  # (ndarray.dot: the same BLAS call as @, less dispatch)
        v = self._warm_xdot
        if self._warm_qddot is not None and v is not None:
            vv = float(v.dot(v))
            if vv > 0.0:
                lam = float(dx.dot(v)) / vv
                tangent += (0.5 * lam * lam) * self._warm_qddot
        return pin.integrate(self.model, self._q_warm, tangent), self._warm_inverse

    def active_coordinates(self, x: Sequence[float], q_seed: Optional[np.ndarray] = None) -> np.ndarray:
        """q_a(x): the actuated joints' positions (m or rad) at task coordinates x."""
        return self.configuration(x, q_seed)[self.active_idx_q].copy()

    def task_coordinates(self, q_active: Sequence[float], q_seed: Optional[np.ndarray] = None) -> np.ndarray:
        """Forward kinematics: task coordinates x for actuated joint positions q_a, from a seed."""
        seed = self._q_warm if q_seed is None else q_seed
        q = kinematics.forward_kinematics(self, np.asarray(q_active, dtype=float), seed)
        self._q_warm, self._warm_phi, self._warm_inverse = q, None, None
        return self.task.coordinates(self.data, q)

    def reset_warm_start(self) -> None:
        """Warm-start the next kinematics from the home configuration."""
        self._q_warm = self.home_q.copy()
        self._warm_x: Optional[np.ndarray] = None
        self._warm_phi: Optional[np.ndarray] = None
        self._warm_inverse: Optional[np.ndarray] = None
        self._warm_xdot: Optional[np.ndarray] = None
        self._warm_qddot: Optional[np.ndarray] = None

    # -- dynamics -----------------------------------------------------------------------------
    def dynamics(
        self, x: Sequence[float], xdot: Optional[Sequence[float]] = None, q_seed: Optional[np.ndarray] = None
    ) -> TaskDynamics:
        """Task-space dynamics M(x) ẍ + b(x, ẋ) = J(x) τ at (x, ẋ); ẋ defaults to zero."""
        x = np.asarray(x, dtype=float)
        xdot = np.zeros(self.dim) if xdot is None else np.asarray(xdot, dtype=float)
        if self._joint_phi is not None:  # an open chain in joint coordinates: q = x
            state = joint_space_dynamics(self, x, xdot, self._joint_phi)
            self.remember_state(state.x, state.xdot, None, None, state.qddot_drift)
            return state
        q = self.configuration(x, q_seed)  # leaves the Jacobians at q in self.data
        state = task_dynamics(self, x, xdot, q)
        self.remember_state(state.x, state.xdot, state.phi, state.square_inverse, state.qddot_drift)
        return state

    def remember_state(self, x: np.ndarray, xdot: np.ndarray, phi: np.ndarray, inverse: Optional[np.ndarray],
                       qddot_drift: np.ndarray) -> None:
        """The state the next :meth:`predicted_configuration` starts from (after the kinematics at x
        set the configuration): Φ, [K_sel; J_x]⁻¹ (None: no chord step) and q̈_d there."""
        self._warm_x, self._warm_xdot, self._warm_phi = x, xdot, phi
        self._warm_inverse, self._warm_qddot = inverse, qddot_drift

    def rigid_constraint_models(self) -> "pin.StdVec_RigidConstraintModel":
        """The closures as Pinocchio constraint models, ready for ``initConstraintDynamics``."""
        models = pin.StdVec_RigidConstraintModel()
        for closure in self.closures:
            for constraint in closure.rigid_constraint_models(self.model):
                models.append(constraint)
        return models


def _contiguous(rows: np.ndarray) -> slice | np.ndarray:
    """slice(a, b) if rows == [a, a + 1, …, b − 1] (or empty), else rows itself."""
    if rows.size == 0:
        return slice(0, 0)
    first, last = int(rows[0]), int(rows[-1])
    return slice(first, last + 1) if last - first + 1 == rows.size and np.all(np.diff(rows) == 1) else rows


def load_robot(path: str | os.PathLike[str], open_chain: bool = False,
               limits: ResourceLimits = DEFAULT_LIMITS, task=None, actuators: Sequence = ()) -> ClosedChainRobot:
    """Load a robot:

    * a closed-chain robot file (URDF + ``<pmsing>``);
    * an MJCF file (``*.xml`` whose root is ``<mujoco>``; :mod:`.mjcf_file`), with ``task``
      (``"FRAME[:AXES]"``) and optionally ``actuators`` (``"NAME=MIN:MAX"``) for what MJCF lacks;
    * an SDF file (``*.sdf``; :mod:`.sdf_file`), with ``task`` and optionally ``actuators``;
    * a robot spec (``*.yaml`` with ``model:`` naming a URDF or MJCF file beside it; :mod:`.robot_spec`);
    * a Gepetto ``example-parallel-robots`` directory or its ``robot.yaml`` (:mod:`.gepetto_layout`),
      with ``task`` and optionally ``actuators``;
    * ``example-robot-data:NAME`` (a plain URDF of that package, read as an open chain), or with
      ``open_chain`` a plain URDF as an open chain (task = joint space, all revolute/prismatic joints
      actuated with their URDF effort limits).

    ``task`` and ``actuators`` are refused for robot files that declare them already. Notices the
    reader issued (assumed limits) are in ``robot.robot_file.notices``."""
    text = os.fspath(path)
    if isinstance(text, str) and os.path.splitext(text)[1].lower() in (".xml", ".mjcf") and _looks_like_mjcf(text):
        from .mjcf_file import load_mjcf_file

        return ClosedChainRobot(load_mjcf_file(text, task, actuators, limits))
    if isinstance(text, str) and os.path.splitext(text)[1].lower() == ".sdf":
        from .sdf_file import load_sdf_file

        return ClosedChainRobot(load_sdf_file(text, task, actuators, limits))
    if isinstance(text, str) and _is_robot_spec(text):
        if task is not None or actuators:
            raise RobotFileFormatError(f"{text}: a robot spec declares its task and actuators itself")
        from .robot_spec import load_robot_spec

        return ClosedChainRobot(load_robot_spec(text, limits))
    if isinstance(text, str) and _is_gepetto_layout(text):
        from .gepetto_layout import load_gepetto_layout

        return ClosedChainRobot(load_gepetto_layout(text, task, actuators, limits))
    if task is not None or actuators:
        raise RobotFileFormatError(f"{text}: --task and --actuator apply to formats without these declarations "
                                   "(MJCF); this file declares its own")
    if isinstance(text, str) and text.startswith(example_robots.PREFIX):
        return ClosedChainRobot(load_open_chain_file(example_robots.example_robot_path(text[len(example_robots.PREFIX):]),
                                                     limits))
    if open_chain:
        return ClosedChainRobot(load_open_chain_file(path, limits))
    try:
        return ClosedChainRobot.from_file(path, limits)
    except RobotFileFormatError as exc:
        if "<pmsing>" in str(exc):
            raise RobotFileFormatError(f"{exc} (for a plain URDF use --open-chain)") from None
        raise


def _is_robot_spec(path: str) -> bool:
    from .robot_spec import is_robot_spec

    return is_robot_spec(path)


def _is_gepetto_layout(path: str) -> bool:
    from .gepetto_layout import is_gepetto_layout

    return is_gepetto_layout(path)


def _looks_like_mjcf(path: str) -> bool:
    from .mjcf_file import is_mjcf_text

    try:
        with open(path, "rb") as stream:
            head = stream.read(8192).decode("utf-8", "replace")
    except OSError:
        return False  # the loaders report a missing file
    return is_mjcf_text(head)
