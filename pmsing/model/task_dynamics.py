"""Task-space dynamics of a closed chain, projected from Pinocchio's tree quantities.

With closure Jacobian K (rows of every closure, possibly redundant) and task Jacobian J_x, the tree
velocities that respect the closures and produce the task velocity ẋ are q̇ = Φ ẋ:

    K Φ = 0,   J_x Φ = I   (Φ is nv × n).

Differentiating K q̇ = 0 and J_x q̇ = ẋ gives q̈ = Φ ẍ + q̈_d, where the drift acceleration solves
K q̈_d = −γ_K, J_x q̈_d = −γ_x (γ = J̇ q̇ from classical accelerations at q̈ = 0).
Projecting the tree dynamics M_t q̈ + h_t = S_aᵀ τ + Kᵀ λ onto Φ (Kᵀλ vanishes since K Φ = 0)
gives the thesis's (1.3):

    M(x) ẍ + b(x, ẋ) = J(x) τ,   M = Φᵀ M_t Φ,   b = Φᵀ (M_t q̈_d + h_t),   J = (S_a Φ)ᵀ,

so that Jᵀ ẋ = q̇_a: column j of J is the gradient of actuator j's coordinate with respect to x
(for the leg pair, the unit leg vector). b splits into b_gravity = Φᵀ g_t (the gradient of the
potential energy) and b_velocity = b − b_gravity, which is quadratic in ẋ.

Both linear systems are solved with the square matrix A = [K_sel; J_x] of independent closure rows
(see :mod:`.kinematics`); the solution is accepted only if *all* closure rows satisfy K Φ ≈ 0.
Otherwise an SVD of K (rank-revealing, any redundancy) gives the null space N and Φ = N (J_x N)⁻¹.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Callable, Optional

import numpy as np
import pinocchio as pin

from .exceptions import WorkspaceError
from ..linalg import identity, inverse_in_errstate, max_abs, square_solve
from .kinematics import closure_drift, closure_jacobian

if TYPE_CHECKING:
    from .robot import ClosedChainRobot

#: Singular values of K below this times the largest are treated as zero (redundant rows).
RANK_TOLERANCE = 1e-9
#: Task coordinates must fix the configuration: σ_min(J_x N) / σ_max(J_x N) above this.
TASK_CONDITION_TOLERANCE = 1e-10
#: The fast path's inverse of [K_sel; J_x] is rejected when an entry exceeds this (ill-conditioned).
MAX_FAST_INVERSE_ENTRY = 1e8
#: The fast path's Φ is accepted when max |K Φ| ≤ this × (1 + max |Φ|).
NULL_SPACE_TOLERANCE = 1e-9


@dataclasses.dataclass(slots=True)
class TaskDynamics:
    """M(x) ẍ + b(x, ẋ) = J(x) τ at one state, with the quantities it was computed from.

    Units: M in kg (translations) or kg m² (rotations); b and J τ in N / N m; J dimensionless for
    prismatic actuators and a translation task, m or m⁻¹ where rotations mix in.
    """

    x: np.ndarray
    xdot: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    M: np.ndarray
    b: np.ndarray
    b_velocity: np.ndarray
    b_gravity: np.ndarray
    J: np.ndarray
    phi: np.ndarray
    q_active: np.ndarray
    qdot_active: np.ndarray
    closure_residual: float
    #: [K_sel; J_x]⁻¹ at q when the fast path applied (the next inverse kinematics' Newton matrix).
    square_inverse: Optional[np.ndarray] = None
    #: q̈ at ẍ = 0 (the drift acceleration q̈_d): the second derivative of q along x + λẋ.
    qddot_drift: Optional[np.ndarray] = None

    @property
    def singular_values_J(self) -> np.ndarray:
        """Singular values of J, largest first (the smallest is 0 at a force singularity)."""
        return np.linalg.svd(self.J, compute_uv=False)

    @property
    def sigma_min_J(self) -> float:
        return float(self.singular_values_J[-1])

    @property
    def sigma_max_J(self) -> float:
        return float(self.singular_values_J[0])

    def __repr__(self) -> str:
        return (
            f"TaskDynamics(x={np.array2string(self.x, precision=4)}, sigma_min_J={self.sigma_min_J:.3g}, "
            f"closure_residual={self.closure_residual:.2g})"
        )


class VelocityMap:
    """Φ at one configuration and the solver of K q̈ = −γ_K, J_x q̈ = −γ_x.

    ``square_inverse`` is A⁻¹ for A = [K_sel; J_x] when the fast path applies (else None); the
    inverse kinematics reuses it as the Newton matrix of the next, nearby solve.
    """

    def __init__(self, robot: "ClosedChainRobot", in_errstate: bool = False) -> None:
        model, data = robot.model, robot.data
        self.nv = nv = model.nv
        self.n = robot.task.dim
        self.J_x = J_x = robot.task.jacobian(model, data)
        self.K = K = closure_jacobian(robot)
        self.rows = rows = robot.independent_rows
        self._row_index = index = robot.independent_index
        # in_errstate: the caller runs under np.errstate(invalid/divide/over ignored), so the inverse
        # may come from LAPACK without numpy.linalg's wrapper (a singular A shows as NaN entries).
        self.square_inverse = None
        if _square_rows(robot):
            A = np.concatenate((K[index], J_x))
            inverse = inverse_in_errstate(A) if in_errstate else square_solve(A, identity(nv))
            # An ill-conditioned square system shows as huge entries; the SVD path then decides.
            if inverse is not None and max_abs(inverse) < MAX_FAST_INVERSE_ENTRY:
                phi = inverse[:, rows.size:]
                # K_sel Φ = 0 by construction; the redundant rows must vanish too, or the selection no
                # longer spans K's row space (then the SVD path decides).
                if not robot.redundant_rows.size or max_abs(K[robot.redundant_index] @ phi) <= (
                        NULL_SPACE_TOLERANCE * (1 + max_abs(phi))):
                    self.square_inverse, self.phi = inverse, phi
        if self.square_inverse is None:
            self._svd_path()

    def _svd_path(self) -> None:
        if self.K.shape[0]:
            U, S, Vt = np.linalg.svd(self.K)
            rank = int(np.sum(S > RANK_TOLERANCE * max(S[0], 1.0)))
            N = Vt[rank:].T
            self._K_pinv = Vt[:rank].T @ (U[:, :rank].T / S[:rank, None])
        else:
            N = np.eye(self.nv)
            self._K_pinv = np.zeros((self.nv, 0))
        if N.shape[1] != self.n:
            raise WorkspaceError(
                f"the closures leave {N.shape[1]} degrees of freedom instead of {self.n} (a constraint singularity)"
            )
        W = self.J_x @ N
        sv = np.linalg.svd(W, compute_uv=False)
        if sv[-1] <= TASK_CONDITION_TOLERANCE * max(sv[0], 1.0):
            raise WorkspaceError("the task coordinates do not determine the configuration here")
        self.phi = N @ np.linalg.inv(W)

    def drift(self, robot: "ClosedChainRobot", q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """q̈_d at (q, q̇): the drifts γ = J̇ q̇ from classical accelerations at q̈ = 0, then
        :meth:`drift_acceleration` (leaves the velocities of that pass in ``robot.data``)."""
        pin.forwardKinematics(robot.model, robot.data, q, qdot, robot.zero_v)
        return self.drift_acceleration(closure_drift(robot), robot.task.drift(robot.model, robot.data))

    def drift_acceleration(self, gamma_K: np.ndarray, gamma_x: np.ndarray) -> np.ndarray:
        """q̈_d with K q̈_d = −γ_K and J_x q̈_d = −γ_x."""
        if self.square_inverse is not None:
            return -(self.square_inverse @ np.concatenate((gamma_K[self._row_index], gamma_x)))
        qddot_p = -self._K_pinv @ gamma_K
        return qddot_p + self.phi @ (-gamma_x - self.J_x @ qddot_p)


def task_dynamics(robot: "ClosedChainRobot", x: np.ndarray, xdot: np.ndarray, q: np.ndarray) -> TaskDynamics:
    """M, b, J at task state (x, ẋ), given the closed configuration q whose Jacobians are in data.

    Call right after the kinematics solved for q: it reads their Jacobians and closure residual.
    x and ẋ must be float arrays (they are stored, not copied).
    """
    model, data = robot.model, robot.data
    velocity_map = VelocityMap(robot)
    phi = velocity_map.phi
    qdot = phi @ xdot
    qddot_d = velocity_map.drift(robot, q, qdot)

    M_tree = pin.crba(model, data, q)  # upper triangle filled
    flat = M_tree.reshape(-1)
    flat[robot.lower_flat] = flat[robot.upper_flat]
    h_tree = pin.rnea(model, data, q, qdot, robot.zero_v)  # (2.8)'s h_t: RNEA at q̈ = 0, as tree_bias
    g_tree = pin.computeGeneralizedGravity(model, data, q)

    phi_T = phi.T
    M = phi_T @ (M_tree @ phi)
    b = phi_T @ (M_tree @ qddot_d + h_tree)
    b_gravity = phi_T @ g_tree
    return TaskDynamics(
        x=x,
        xdot=xdot,
        q=q,
        qdot=qdot,
        M=M,
        b=b,
        b_velocity=b - b_gravity,
        b_gravity=b_gravity,
        J=phi[robot.active_idx_v].T,
        phi=phi,
        q_active=q[robot.active_idx_q],
        qdot_active=qdot[robot.active_idx_v],
        closure_residual=robot.last_closure_residual,
        square_inverse=velocity_map.square_inverse,
        qddot_drift=qddot_d,
    )



def joint_space_selection(robot: "ClosedChainRobot") -> Optional[np.ndarray]:
    """Φ of an open chain in joint coordinates (the constant selection q̇ = Φ ẋ), else None."""
    if not _in_joint_space(robot):
        return None
    task = robot.task
    phi = np.zeros((robot.model.nv, task.dim))
    phi[task.idx_v, np.arange(task.dim)] = 1.0
    return phi


def _joint_configuration(x: np.ndarray) -> Callable[[], str]:
    """The joint-space errors' description of a state x (built only when an error is raised)."""
    return lambda: f"joint configuration {np.array2string(x, precision=6)}"


def joint_space_dynamics(robot: "ClosedChainRobot", x: np.ndarray, xdot: np.ndarray, phi: np.ndarray) -> TaskDynamics:
    """:func:`task_dynamics` of an open chain in joint coordinates, without kinematics to solve:
    q = x (up to the joints' order), Φ the constant selection, q̈_d = 0 — what
    :func:`task_dynamics_along` computes per node there. Joint limits are checked as the inverse
    kinematics does; a non-finite x is outside the workspace.

    Φ selects joints, so Φᵀ M_t Φ, Φᵀ h_t and Φᵀ g_t are the rows and columns of the joints in task
    order — taken by indexing (the same values as the products by a 0/1 matrix; no NaN spread from a
    multiplication by zero)."""
    q, qdot, M, b, b_gravity = joint_space_terms(robot, x, xdot)
    return TaskDynamics(x=x, xdot=xdot, q=q, qdot=qdot, M=M, b=b, b_velocity=b - b_gravity, b_gravity=b_gravity,
                        J=phi[robot.active_idx_v].T, phi=phi, q_active=q[robot.active_idx_q],
                        qdot_active=qdot[robot.active_idx_v], closure_residual=0.0, square_inverse=None,
                        qddot_drift=np.zeros(robot.model.nv))


def joint_space_terms(robot: "ClosedChainRobot", x: np.ndarray, xdot: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, M, b, b_gravity) of :func:`joint_space_dynamics` (the path coefficients' evaluation
    takes these alone); sets the robot's warm start to q, as the kinematics would."""
    model, data, task = robot.model, robot.data, robot.task
    if not all(map(math.isfinite, x.tolist())):  # (np.isfinite(x).all() in plain floats: 4× faster on 6)
        raise WorkspaceError(f"{_joint_configuration(x)()} is not finite")
    index = task.idx_v  # = idx_q (_in_joint_space)
    q = np.empty(model.nq)
    q[index] = x
    robot.check_joint_limits(q, _joint_configuration(x))
    qdot = np.zeros(model.nv)
    qdot[index] = xdot
    M_tree = pin.crba(model, data, q)  # upper triangle filled (a new array)
    flat = M_tree.reshape(-1)
    flat[robot.lower_flat] = flat[robot.upper_flat]
    h_tree = pin.rnea(model, data, q, qdot, robot.zero_v)  # (2.8)'s h_t: RNEA at q̈ = 0, as tree_bias
    g_tree = pin.computeGeneralizedGravity(model, data, q)
    M, b, b_gravity = _select_joints(robot, M_tree, h_tree, g_tree)
    robot._q_warm, robot.last_closure_residual = q, 0.0
    return q, qdot, M, b, b_gravity


def _select_joints(robot: "ClosedChainRobot", M_tree: np.ndarray, h_tree: np.ndarray, g_tree: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Φᵀ M_t Φ, Φᵀ h_t, Φᵀ g_t for the joint selection Φ (arrays with a leading node axis or not): the
    task-ordered joints' rows and columns (the arrays themselves when the order is the tree's; that
    test is kept with the task's index array it was made for — a new task has a new array)."""
    index = robot.task.idx_v
    known = robot.__dict__.get("_joint_order")  # (index, whether it is the tree's order) of the last task
    if known is None or known[0] is not index:
        known = robot._joint_order = (index, bool(np.array_equal(index, np.arange(robot.model.nv))))
    if known[1]:
        return M_tree, h_tree, g_tree
    return M_tree[..., index[:, None], index], h_tree[..., index], g_tree[..., index]


def _in_joint_space(robot: "ClosedChainRobot") -> bool:
    """An open chain whose task is all its one-DOF joints (nq = nv = task dim, q and v indices alike)."""
    from .task_space import JointTask

    task, model = robot.task, robot.model
    if robot.closures or not isinstance(task, JointTask) or not model.nq == model.nv == task.dim:
        return False
    return sorted(task.idx_q.tolist()) == list(range(model.nq)) and np.array_equal(task.idx_q, task.idx_v)


@dataclasses.dataclass(slots=True)
class TaskDynamicsAlong:
    """M, b, J at a sequence of task states (x_k, ẋ_k): arrays with a leading node axis.

    The same quantities as :class:`TaskDynamics` (units there), for N states: q (N, nq), M (N, n, n),
    b_velocity and b_gravity (N, n), J (N, n, n_a).
    """

    q: np.ndarray
    M: np.ndarray
    b_velocity: np.ndarray
    b_gravity: np.ndarray
    J: np.ndarray
    #: Φ (N, nv, n) and the drift acceleration q̈_d (N, nv) at each state.
    phi: np.ndarray
    qddot_drift: np.ndarray

    def __repr__(self) -> str:
        return f"TaskDynamicsAlong(states={self.q.shape[0]})"


def task_dynamics_along(robot: "ClosedChainRobot", X: np.ndarray, Xdot: np.ndarray,
                        progress=None, q_seed: Optional[np.ndarray] = None) -> TaskDynamicsAlong:
    """:meth:`ClosedChainRobot.dynamics` at the states (X[k], Xdot[k]) in order, warm-starting each
    configuration from the previous one (the robot's predictor and chord step), the first from
    ``q_seed`` (default: the home configuration).

    The per-state loop keeps only what needs Pinocchio at that configuration — the kinematics, Φ,
    the drift q̈_d and the tree's M_t; h_t and g_t of all states are two batched RNEA calls
    (:func:`tree_bias`); the projections M = Φᵀ M_t Φ,
    b = Φᵀ (M_t q̈_d + h_t), b_gravity = Φᵀ g_t and J = (S_a Φ)ᵀ are then one stacked product each,
    instead of a handful of small numpy calls per state. On a :class:`WorkspaceError` the exception
    carries ``node_index``, the failing state's index.
    """
    model, data = robot.model, robot.data
    task = robot.task
    count = X.shape[0]
    nv, n = model.nv, task.dim
    Q = np.empty((count, model.nq))
    Phi = np.empty((count, nv, n))
    M_tree = np.empty((count, nv, nv))
    H = np.empty((count, nv))
    G = np.empty((count, nv))
    Qdd = np.empty((count, nv))
    Qdot = np.empty((count, nv))
    crba = pin.crba
    robot.reset_warm_start()
    if q_seed is not None:
        robot._q_warm = np.array(q_seed, dtype=float)
    joint_space = robot._joint_phi is not None  # (joint_space_selection)
    if joint_space:
        # Open chain in joint coordinates: q = x up to the joints' order, Φ the constant selection,
        # q̈_d = 0 — no kinematics to solve (the same quantities the general loop computes).
        phi = robot._joint_phi
        Q[:, task.idx_q] = X
        Phi[:] = phi
        Qdd[:] = 0.0
        Qdot[:] = 0.0
        Qdot[:, task.idx_v] = Xdot
        # The joint limits of all states at once (the first state outside them raises what the
        # per-state test raises, with its node_index); the loop below then only calls Pinocchio.
        _check_joint_limits(robot, X, Q, count, _joint_configuration)
    # (LAPACK's inverse without numpy.linalg's wrapper: a singular matrix shows as NaN, see VelocityMap.)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        if joint_space:  # (only M_t per state: the rows of Q themselves, no kinematics)
            for k, q in enumerate(Q):
                M_tree[k] = crba(model, data, q)  # upper triangle filled
                if progress is not None:
                    progress(k + 1, count)
        elif _square_rows(robot):
            _square_chain_nodes(robot, X, Xdot, Q, Qdot, Phi, Qdd, M_tree, progress)
        else:
            for k in range(count):
                x, xdot = X[k], Xdot[k]
                try:
                    q = robot.configuration(x)  # leaves the Jacobians at q in data
                    velocity_map = VelocityMap(robot, in_errstate=True)
                except WorkspaceError as exc:
                    exc.node_index = k
                    raise
                phi = velocity_map.phi
                qdot = phi @ xdot
                qddot_d = velocity_map.drift(robot, q, qdot)
                Q[k], Qdot[k], Phi[k], Qdd[k] = q, qdot, phi, qddot_d
                robot.remember_state(x, xdot, phi, velocity_map.square_inverse, qddot_d)
                M_tree[k] = crba(model, data, q)  # upper triangle filled
                if progress is not None:
                    progress(k + 1, count)
    if joint_space and count:
        robot._q_warm, robot.last_closure_residual = Q[-1].copy(), 0.0
    tree_bias(robot, Q, Qdot, H, G)
    flat = M_tree.reshape(count, -1)
    flat[:, robot.lower_flat] = flat[:, robot.upper_flat]
    if joint_space:  # (the selection by indexing, as joint_space_dynamics does)
        M, b, b_gravity = _select_joints(robot, M_tree, H, G)
        return TaskDynamicsAlong(q=Q, M=M, b_velocity=b - b_gravity, b_gravity=b_gravity,
                                 J=Phi[:, robot.active_idx_v, :].transpose(0, 2, 1), phi=Phi, qddot_drift=Qdd)
    Phi_T = Phi.transpose(0, 2, 1)
    M = Phi_T @ (M_tree @ Phi)
    b = (Phi_T @ ((M_tree @ Qdd[:, :, None]) + H[:, :, None]))[:, :, 0]
    b_gravity = (Phi_T @ G[:, :, None])[:, :, 0]
    return TaskDynamicsAlong(q=Q, M=M, b_velocity=b - b_gravity, b_gravity=b_gravity,
                             J=Phi[:, robot.active_idx_v, :].transpose(0, 2, 1), phi=Phi, qddot_drift=Qdd)


#: From this many states on, :func:`tree_bias` runs Pinocchio's batched RNEA (its ModelPool costs
#: 30–110 µs to build); below, one ``rnea`` per state — the same arithmetic, the same bits.
BATCHED_BIAS_STATES = 32


def tree_bias(robot: "ClosedChainRobot", Q: np.ndarray, Qdot: np.ndarray, H: np.ndarray, G: np.ndarray) -> None:
    """Fill H[k] = h_t(q_k, q̇_k) (Coriolis, centrifugal and gravity forces, N or N m per tree
    velocity) and G[k] = g_t(q_k) for the states in Q (N, nq), Qdot (N, nv): the RNEA at zero
    acceleration, h_t = RNEA(q, q̇, 0) and g_t = RNEA(q, 0, 0), as :func:`task_dynamics` computes
    them one state at a time.

    Many states go through ``pin.rneaInParallel`` on one thread (the batch runs in C++, about half
    a per-state loop's cost): a ModelPool copies the model for each call, so a model changed after
    loading is never read stale. The batched RNEA equals the per-state ``rnea`` bit for bit; g_t
    equals ``computeGeneralizedGravity``'s (both checked by the tests)."""
    model, data = robot.model, robot.data
    count = Q.shape[0]
    if count == 0:
        return
    if count >= BATCHED_BIAS_STATES:
        zero = np.zeros((count, model.nv))
        pool = pin.ModelPool(model, 1)
        # (C-ordered (N, ·) arrays transposed are the column-major (·, N) matrices Pinocchio reads
        # and writes in place)
        pin.rneaInParallel(1, pool, Q.T, Qdot.T, zero.T, H.T)
        pin.rneaInParallel(1, pool, Q.T, zero.T, zero.T, G.T)
        return
    rnea, zero_v = pin.rnea, robot.zero_v
    for k in range(count):
        H[k] = rnea(model, data, Q[k], Qdot[k], zero_v)
        G[k] = rnea(model, data, Q[k], zero_v, zero_v)


def _check_joint_limits(robot: "ClosedChainRobot", X: np.ndarray, Q: np.ndarray, count: int,
                        describe: Optional[Callable[[np.ndarray], Callable[[], str]]] = None) -> None:
    """The joint-limit test of the inverse kinematics (or, with ``describe`` = the state's description
    there, of :func:`joint_space_dynamics`) for the states 0 … count − 1 at once: the first one outside
    its limits raises what ``robot.check_joint_limits`` raises there, with its ``node_index`` (a nan
    passes, as there: the residual tests reject it)."""
    from .kinematics import _describe

    if count == 0 or robot._limited_q.size == 0:
        return
    values = Q[:count, robot._limited_q]
    outside = ((values < robot._lower_slack) | (values > robot._upper_slack)).any(axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        what = _describe("inverse kinematics at x", X[k]) if describe is None else describe(X[k])
        try:
            robot.check_joint_limits(Q[k], what)
        except WorkspaceError as exc:
            exc.node_index = k
            raise


def _square_rows(robot: "ClosedChainRobot") -> bool:
    """Whether [K_sel; J_x] is square (the fast path of :class:`VelocityMap`)."""
    rows = robot.independent_rows
    return rows is not None and rows.size + robot.task.dim == robot.model.nv


def _square_chain_nodes(robot: "ClosedChainRobot", X: np.ndarray, Xdot: np.ndarray, Q: np.ndarray,
                        Qdot: np.ndarray, Phi: np.ndarray, Qdd: np.ndarray, M_tree: np.ndarray, progress) -> None:
    """The per-state loop of :func:`task_dynamics_along` for a closed chain with square [K_sel; J_x]
    (fills Q, q̇, Φ, q̈_d and M_t; :func:`tree_bias` then takes h_t, g_t from Q and q̇), run under the
    caller's errstate.

    Per state it does what :meth:`ClosedChainRobot.configuration` and :class:`VelocityMap` do, with
    fewer Python-level steps: the predicted seed and one chord step with the last inverse, accepted
    when every closure and task residual is below KINEMATICS_TOLERANCE (else the general Newton
    solve from the same prediction); A⁻¹ at the solution; Φ, q̈_d from it, or :class:`VelocityMap`'s
    SVD path at once where A⁻¹ is singular or ill-conditioned. The joint-limit test of the accepted
    chord steps and the test that the redundant closure rows vanish on Φ run once for all states
    afterwards (on an error inside the loop the limits of the states before it are tested first, so
    the first state that fails is reported, as state by state); a state that fails the second is
    recomputed by :class:`VelocityMap` — the same acceptance rules as the state-by-state reference,
    which the tests compare to.
    """
    from .kinematics import KINEMATICS_MAX_STEP, KINEMATICS_TOLERANCE, closure_residual

    model, data, task = robot.model, robot.data, robot.task
    count, nv = X.shape[0], model.nv
    index, r = robot.independent_index, robot.independent_rows.size
    K_all = np.empty((count, sum(c.rows for c in robot.closures), nv))
    decided = np.zeros(count, dtype=bool)  # states VelocityMap already took (its SVD path)
    crba = pin.crba
    jacobians, placements, integrate = pin.computeJointJacobians, pin.updateFramePlacements, pin.integrate
    frames_at = pin.framesForwardKinematics
    forward, zero_v, concatenate = pin.forwardKinematics, robot.zero_v, np.concatenate
    max_step_squared = KINEMATICS_MAX_STEP**2
    for k in range(count):
        x, xdot = X[k], Xdot[k]
        try:
            q = None
            if robot._warm_phi is not None and robot._warm_inverse is not None:
                seed, step_inverse = robot.predicted_configuration(x)
                frames_at(model, data, seed)  # (the seed's placements only: its Jacobians are never read)
                # (ndarray.dot: the same BLAS call as @, with less dispatch on these small arrays)
                step = step_inverse.dot(-concatenate((closure_residual(robot)[index], task.residual(data, seed, x))))
                if float(step.dot(step)) <= max_step_squared:
                    q = integrate(model, seed, step)
                    jacobians(model, data, q)
                    placements(model, data)
                    r_closure = closure_residual(robot)
                    closure_norm, task_norm = max_abs(r_closure), max_abs(task.residual(data, q, x))
                    if closure_norm < KINEMATICS_TOLERANCE and task_norm < KINEMATICS_TOLERANCE:  # (nan fails)
                        # (its joint limits are checked for all states after the loop)
                        robot.last_closure_residual = closure_norm
                        robot._q_warm = q
                    else:
                        q = None
            if q is None:
                q = robot.configuration(x)  # the general solve (checks the joint limits itself)
        except WorkspaceError as exc:
            _check_joint_limits(robot, X, Q, k)  # an earlier state outside its limits fails first
            exc.node_index = k
            raise
        K = closure_jacobian(robot)
        inverse = inverse_in_errstate(concatenate((K[index], task.jacobian(model, data))))
        if max_abs(inverse) < MAX_FAST_INVERSE_ENTRY:  # (nan fails)
            phi = inverse[:, r:]
            qdot = phi.dot(xdot)
            forward(model, data, q, qdot, zero_v)
            qddot_d = -(inverse.dot(concatenate((closure_drift(robot)[index], task.drift(model, data)))))
        else:  # singular or ill-conditioned A: VelocityMap's SVD path now (the next prediction needs Φ)
            try:
                velocity_map = VelocityMap(robot, in_errstate=True)
            except WorkspaceError as exc:  # (a state outside its joint limits, this one included, fails first)
                _check_joint_limits(robot, X, np.concatenate([Q[:k], q[None]]), k + 1)
                exc.node_index = k
                raise
            phi = velocity_map.phi
            qdot = phi @ xdot
            qddot_d = velocity_map.drift(robot, q, qdot)
            inverse = velocity_map.square_inverse
            decided[k] = True
        Q[k], Qdot[k], Phi[k], Qdd[k], K_all[k] = q, qdot, phi, qddot_d, K
        robot.remember_state(x, xdot, phi, inverse, qddot_d)  # (inverse None: the next step is full Newton)
        M_tree[k] = crba(model, data, q)  # upper triangle filled
        if progress is not None:
            progress(k + 1, count)
    _check_joint_limits(robot, X, Q, count)
    # VelocityMap's remaining acceptance test, for all states at once: the redundant closure rows
    # must vanish on Φ (else the selected rows no longer span K's row space).
    if not robot.redundant_rows.size:
        return
    off = np.abs(K_all[:, robot.redundant_index] @ Phi).max(axis=(1, 2))
    sound = decided | (off <= NULL_SPACE_TOLERANCE * (1.0 + np.abs(Phi).max(axis=(1, 2))))
    for k in np.flatnonzero(~sound).tolist():
        q = Q[k]
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        velocity_map = VelocityMap(robot, in_errstate=True)
        Phi[k] = velocity_map.phi
        qdot = velocity_map.phi @ Xdot[k]
        Qdd[k] = velocity_map.drift(robot, q, qdot)
        Qdot[k] = qdot
