"""The thesis's two controllers, on the measured task state (x, ẋ), at a fixed control rate.

Conventional (2.29, 2.30), with the timed reference r(t) = r(s(t)):

    ẍ_c = r̈ − K_p (x − r) − K_v (ẋ − ṙ) − K_i ∫(x − r) dt,      τ = J#(x) (M(x) ẍ_c + b(x, ẋ)).

Modified (Dahl and Nielsen; 3.1–3.7): s and ṡ are controller states, the reference is ṡ_r(s) of
a planned trajectory with s̈_r(s) = ṡ_r′(s) ṡ_r(s) (3.2), and

    ẍ_c = −K_p (x − r(s)) − K_v (ẋ − r′(s) ṡ) − K_i ∫(x − r(s)) dt                    (3.3)
    s̈_c = s̈_r(s) + (α/2)(ṡ_r(s)² − ṡ²)                                               (3.4)
    a_c = M r′,  b_c = M (r″ ṡ² + ẍ_c) + b;  s̈_c clipped into [s̈_min, s̈_max]          (3.6)
    τ_c = J# (M (r′ s̈_c + ẍ_c + r″ ṡ²) + b)                                             (3.7)

with M, b, J of the controller's (nominal) model at the measured state. When no s̈ is feasible, ẍ_c
and s̈_c stay unclipped and the actuators saturate (thesis 3.1). J# drops singular values below
``CONTROL_SIGMA_TOLERANCE`` times the largest (2.15, 2.16). The bounds of (3.6) come from pmsing's
exact canonical form, which equals Algorithm I's result for square J (see the tests) and also
handles singular J.
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..feasibility.canonical import regular_inverse, regular_inverses, rows_at, sddot_interval
from ..model import ClosedChainRobot
from ..path.base import Path
from ..trajectory.profile import HermiteCurve, PhaseTrajectory

#: Relative σ_tol of the controllers' pseudo-inverse J# (2.15, 2.16).
CONTROL_SIGMA_TOLERANCE = 1e-6


#: The s range of the thesis's paths (s ∈ [−2, 5]), on which its α = 40 was chosen.
THESIS_S_RANGE = 7.0


@dataclasses.dataclass(frozen=True)
class ControllerGains:
    """Diagonal gains (thesis ch. 3): K_p = 10000, K_v = 200, K_i = 40, α = 40.

    α is a rate per unit of s: by (3.5), ṡ_r² − ṡ² decays as exp(−α Δs), so the same motion
    parametrized over a shorter s range converges less per fraction of the path — over s ∈ [0, 1],
    seven times less than on the thesis's s ∈ [−2, 5], and a lag left near the end stops the motion
    (ṡ reaches 0 where s̈_c = s̈_r + (α/2)(ṡ_r² − ṡ²) < 0). With ``alpha_per_thesis_range`` (the
    default) the modified controller uses α · THESIS_S_RANGE / (s_f − s_0): exactly α on the thesis's
    paths, and the same convergence per fraction of the path on any other parametrization."""

    kp: float = 10000.0
    kv: float = 200.0
    ki: float = 40.0
    alpha: float = 40.0
    alpha_per_thesis_range: bool = True

    def alpha_for(self, path: Path) -> float:
        """The α (per unit of s) used on ``path``."""
        if not self.alpha_per_thesis_range:
            return self.alpha
        span = float(path.s_end - path.s_start)
        return self.alpha * THESIS_S_RANGE / span if span > 0 else self.alpha


def _pinv(J: np.ndarray) -> np.ndarray:
    """J# with singular values below CONTROL_SIGMA_TOLERANCE·σ_max dropped (2.15, 2.16); one SVD."""
    U, S, Vt = np.linalg.svd(J)
    keep = S > CONTROL_SIGMA_TOLERANCE * S[0]
    return (Vt[: S.size][keep].T / S[keep]) @ U[:, : S.size][:, keep].T


def _algorithm_two(a_hat: Sequence[float], b_hat: Sequence[float], tau_min: Sequence[float],
                   tau_max: Sequence[float]) -> tuple[float, float]:
    """[s̈_min, s̈_max] of â s̈ + b̂ ∈ [τ_min, τ_max] (2.10–2.13); (nan, nan) when empty (floats)."""
    lower, upper = -np.inf, np.inf
    for a, b, lo, hi in zip(a_hat, b_hat, tau_min, tau_max):
        if a > 0.0:
            lower, upper = max(lower, (lo - b) / a), min(upper, (hi - b) / a)
        elif a < 0.0:
            lower, upper = max(lower, (hi - b) / a), min(upper, (lo - b) / a)
        elif not lo <= b <= hi:
            return np.nan, np.nan
    return (lower, upper) if lower <= upper else (np.nan, np.nan)


def modified_law(gains: ControllerGains, alpha: float, reference: HermiteCurve, s: float, sdot: float,
                 r1: np.ndarray, r2: np.ndarray, e: np.ndarray, edot: np.ndarray, integral: np.ndarray,
                 M: np.ndarray, b: np.ndarray, J: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray
                 ) -> tuple[np.ndarray, float, bool]:
    """One step of the modified controller's law (3.3)–(3.7): (τ_c, s̈_c, whether s̈ was feasible).

    ``s``, ``sdot``: the controller's path states; ``e`` = x ⊖ r(s), ``edot`` = ẋ − r′(s) ṡ and
    ``integral`` = ∫e dt; M, b, J: the controller's model at the measured state. When no s̈ is
    feasible, s̈_c stays unclipped and the actuators saturate (thesis 3.1). The controller's per-step
    law, on plain arrays; :func:`modified_law_batch` is the same law for many states at once (the
    robust deviation predictor), with the same operations per state — the tests hold the two to the
    same bits, so :class:`ModifiedController` and the predictor run one law. (One state through the
    batch costs twice as much: numpy's per-call overhead on stacked shapes, at every control step.)
    """
    xddot_c = -gains.kp * e - gains.kv * edot - gains.ki * integral  # (3.3)
    w_r, sddot_r = reference(s, +1)  # ṡ_r², s̈_r (3.2)
    sddot_c = sddot_r + 0.5 * alpha * (w_r - sdot**2)  # (3.4)
    a_c = M @ r1
    b_c = M @ (r2 * sdot**2 + xddot_c) + b
    J_inv = regular_inverse(J)  # J# = J⁻¹ while J is well conditioned
    if J_inv is not None:
        lo, hi = _algorithm_two((J_inv @ a_c).tolist(), (J_inv @ b_c).tolist(), tau_min.tolist(), tau_max.tolist())
    else:  # at or near a singularity: the exact canonical form (any rank)
        rows = rows_at(a_c, np.zeros_like(a_c), b_c, J, tau_min, tau_max)
        lo, hi = sddot_interval(rows.P, rows.q, 0.0)
    feasible = not np.isnan(lo)
    if feasible:
        sddot_c = min(max(sddot_c, lo), hi)  # (3.6)
    force = M @ (r1 * sddot_c + xddot_c + r2 * sdot**2) + b
    tau = (J_inv if J_inv is not None else _pinv(J)) @ force  # (3.7); J# = J⁻¹ at full rank
    return tau, float(sddot_c), bool(feasible)


def path_state_step(sdot, sddot, dt: float):
    """(ṡ_next, Δs) of the modified controller's path state over one period of ``dt`` s with s̈ held,
    as the plant's forces are (zero-order hold): ṡ ≥ 0 (the path is not reversed), and s advances by
    the period's mean ṡ — the exact integral while the clamp does not act, the trapezoid where it
    does. Floats or arrays (the deviation predictor steps every member with this, so its reference
    moves exactly as the controller's). Until 0.3.0.dev4 the step was semi-implicit Euler
    (Δs = ṡ_next dt), which let the reference lead the plant by ½ s̈ dt² a step."""
    sdot_next = np.maximum(sdot + sddot * dt, 0.0)
    return sdot_next, 0.5 * (sdot + sdot_next) * dt


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Aₖ xₖ for every k (a stacked matrix–vector product: one BLAS gemv per k, as Aₖ @ xₖ alone)."""
    return (A @ x[:, :, None])[:, :, 0]


def modified_law_batch(gains: ControllerGains, alpha: float, reference: HermiteCurve, s: Sequence[float],
                       sdot: np.ndarray, r1: np.ndarray, r2: np.ndarray, e: np.ndarray, edot: np.ndarray,
                       integral: np.ndarray, M: np.ndarray, b: np.ndarray, J: np.ndarray, tau_min: np.ndarray,
                       tau_max: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`modified_law` for K states at once (rows: s, ṡ (K,); r′, r″, e, ė, ∫e, b (K, n); M
    (K, n, n); J (K, n, n_a)): (τ_c (K, n_a), s̈_c (K,), feasible (K,)). Each state's arithmetic is its
    own — stacked gemv products, LAPACK inverses and elementwise operations — so a state gives the
    same bits alone or with others."""
    from ..analysis import compiled  # (the compiled scalar steps, when built: the same values)

    count = len(s)
    xddot_c = -gains.kp * e - gains.kv * edot - gains.ki * integral  # (3.3)
    if compiled.reference_at is not None and count:  # ṡ_r², s̈_r (3.2): reference(s, +1) at each s
        w_r, sddot_r = np.empty(count), np.empty(count)
        compiled.reference_at(reference.s, reference.w, reference.u, np.ascontiguousarray(s, dtype=float), 1, w_r,
                              sddot_r)
    else:
        references = [reference(v, +1) for v in np.asarray(s, dtype=float).tolist()]
        w_r = np.array([x[0] for x in references], dtype=float)
        sddot_r = np.array([x[1] for x in references], dtype=float)
    sd2 = sdot * sdot
    sddot_c = sddot_r + 0.5 * alpha * (w_r - sd2)  # (3.4)
    a_c = matvec(M, r1)
    b_c = matvec(M, r2 * sd2[:, None] + xddot_c) + b
    J_inv, regular = regular_inverses(J)  # J# = J⁻¹ while J is well conditioned
    lower, upper = np.full(count, np.nan), np.full(count, np.nan)
    if regular.any():
        if compiled.sddot_bounds is not None:  # _algorithm_two at every regular state
            at = np.flatnonzero(regular)
            lo_r, hi_r = np.empty(at.size), np.empty(at.size)
            compiled.sddot_bounds(np.ascontiguousarray(matvec(J_inv[at], a_c[at])),
                                  np.ascontiguousarray(matvec(J_inv[at], b_c[at])),
                                  np.ascontiguousarray(tau_min, dtype=float), np.ascontiguousarray(tau_max, dtype=float),
                                  lo_r, hi_r)
            lower[at], upper[at] = lo_r, hi_r
        else:
            a_hat, b_hat = matvec(J_inv, a_c).tolist(), matvec(J_inv, b_c).tolist()
            bounds = (tau_min.tolist(), tau_max.tolist())
            for j in np.flatnonzero(regular).tolist():
                lower[j], upper[j] = _algorithm_two(a_hat[j], b_hat[j], *bounds)
    for j in np.flatnonzero(~regular).tolist():  # at or near a singularity: the exact canonical form (any rank)
        rows = rows_at(a_c[j], np.zeros_like(a_c[j]), b_c[j], J[j], tau_min, tau_max)
        lower[j], upper[j] = sddot_interval(rows.P, rows.q, 0.0)
    feasible = ~np.isnan(lower)
    sddot_c = np.where(feasible, np.minimum(np.maximum(sddot_c, lower), upper), sddot_c)  # (3.6)
    force = matvec(M, r1 * sddot_c[:, None] + xddot_c + r2 * sd2[:, None]) + b
    if regular.all():
        return matvec(J_inv, force), sddot_c, feasible  # (3.7); J# = J⁻¹ at full rank
    tau = np.empty((count, J.shape[2]))
    if regular.any():
        tau[regular] = matvec(J_inv[regular], force[regular])
    for j in np.flatnonzero(~regular).tolist():
        tau[j] = _pinv(J[j]) @ force[j]
    return tau, sddot_c, feasible


class _Controller:
    def __init__(self, robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory,
                 gains: ControllerGains = ControllerGains()) -> None:
        self.robot, self.path, self.trajectory, self.gains = robot, path, trajectory, gains
        self.integral = np.zeros(robot.dim)

    def _error(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        return self.robot.task.difference(r, x)  # x ⊖ r


class ConventionalController(_Controller):
    """Computed torque on the timed reference r(t) (2.29, 2.30)."""

    name = "conventional"

    def reference(self, t: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        s, sdot, sddot = self.trajectory.state_at_time(t)
        path = self.path
        r, r1, r2 = path.derivatives(s)
        return s, r, r1 * sdot, r1 * sddot + r2 * sdot * sdot

    def command(self, t: float, x: np.ndarray, xdot: np.ndarray, dt: float) -> tuple[np.ndarray, float, np.ndarray]:
        """(τ, s of the reference, reference position)."""
        g = self.gains
        s, r, rdot, rddot = self.reference(t)
        e = self._error(x, r)
        self.integral += e * dt
        xddot_c = rddot - g.kp * e - g.kv * (xdot - rdot) - g.ki * self.integral
        state = self.robot.dynamics(x, xdot)
        tau = _pinv(state.J) @ (state.M @ xddot_c + state.b)
        return tau, s, r


class ModifiedController(_Controller):
    """Path-velocity control with online time scaling (3.1–3.7)."""

    name = "modified"

    def __init__(self, robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory,
                 gains: ControllerGains = ControllerGains()) -> None:
        super().__init__(robot, path, trajectory, gains)
        self.s = float(trajectory.s[0])
        self.sdot = float(trajectory.sdot[0])
        self._reference = HermiteCurve(trajectory.s, trajectory.sdot**2, trajectory.sddot,
                                       np.arange(trajectory.s.size, dtype=float), "reference")
        self.infeasible_steps = 0
        self.alpha = gains.alpha_for(path)

    def command(self, t: float, x: np.ndarray, xdot: np.ndarray, dt: float) -> tuple[np.ndarray, float, np.ndarray]:
        path = self.path
        s = min(max(self.s, path.s_start), path.s_end)
        r, r1, r2 = path.derivatives(s)
        e = self._error(x, r)
        self.integral += e * dt
        state = self.robot.dynamics(x, xdot)
        tau, sddot_c, feasible = modified_law(self.gains, self.alpha, self._reference, s, self.sdot, r1, r2, e,
                                              xdot - r1 * self.sdot, self.integral, state.M, state.b, state.J,
                                              self.robot.force_min, self.robot.force_max)
        if not feasible:
            self.infeasible_steps += 1
        sdot_next, ds = path_state_step(self.sdot, sddot_c, dt)
        self.s, self.sdot = float(self.s + ds), float(sdot_next)
        return tau, s, r
