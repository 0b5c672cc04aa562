"""Robust verdict, plan and limits: is this path trackable by every plant of a set, within ε, and how fast?

``robust_plan`` plans the fastest trajectory in the robust feasible set (:mod:`.robust_sets`) and
predicts every vertex member's closed-loop deviation on it (:mod:`.deviation`). Two design
variables keep the prediction within the tolerance T:

* the **feedback reserve** ρ — a fraction of each actuator's range kept out of the plan for the
  feedback's transient (the model error itself is already inside the robust set). ρ is not guessed:
  it is the smallest value, found by a secant search on the worst predicted deviation (at most
  ``MAX_DESIGNS`` plans, ``MAX_CLOSING_DESIGNS`` more while none works, to ``RESERVE_RESOLUTION``;
  :func:`_next_reserve`), for which the
  predicted deviation of every vertex stays ≤ T;
* the **crossing speed** at each singular crossing — where the worst predicted deviation lies in a
  crossing's band, that band's ṡ is capped (×``CROSSING_SLOWDOWN`` per round) before ρ is raised.

``robust_verify`` answers robustly trackable within T iff the robust plane is trackable (13-step
procedure on the intersected polygons, bands relaxed as documented) and such a plan exists; the
reason names the place. ``robust_limit`` bisects the largest payload (or mass-scale bound) for which
``robust_verify`` still says yes. A zero-width set is the nominal model: the nominal code path runs
and the results are today's, bit for bit.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Optional

import numpy as np

from ..analysis.verdict import Verification, verify_dynamics, verify_path
from ..gc_pause import gc_paused
from ..model import ClosedChainRobot
from ..path.base import Path
from ..simulation.closed_loop import CONTROL_RATE, check_control_rate
from ..trajectory.exceptions import TrajectoryError
from ..trajectory.profile import PhaseTrajectory
from ..trajectory.time_optimal import SINGULAR_REFINEMENT, plan_time_optimal
from . import forked
from .deviation import PredictedRun, predict_members
from .exceptions import RobustAnalysisError, UncertaintyError
from .robust_sets import CrossingBand, RobustPathDynamics, reserved_robust_dynamics
from .uncertainty_file import Member, UncertaintySet

#: Default tolerance on the path deviation (m).
DEFAULT_TOLERANCE = 2e-3
#: Reserve search: the first reserve tried, at most this many designs, the resolution it stops at,
#: the largest reserve, and the deviation assigned to an untrusted prediction (× the tolerance).
RESERVE_START = 0.15
MAX_DESIGNS = 6
RESERVE_RESOLUTION = 0.025
MAX_RESERVE = 0.9
UNTRUSTED_FACTOR = 10.0
#: A search that has used its ``MAX_DESIGNS`` without finding a reserve that works, while the bracket
#: it still holds is wider than the resolution, goes on for at most this many designs: otherwise a
#: refusal could rest on reserves left untried (the Stewart path with 50 kg stopped with 0.6 planned
#: and 0.675 without a plan, 0.625 and 0.65 never tried). A search that found one stops at the budget.
MAX_CLOSING_DESIGNS = 3
#: When no reserve works although plans exist, the search is repeated on plans for the set widened
#: by these factors about its centre, in turn (still checked on the set's own members), until one
#: works or a widened set has no plan at all.
PLANNING_WIDENINGS = (1.5, 2.0)
#: A crossing whose band holds the worst predicted deviation is slowed by this factor in ṡ per round.
CROSSING_SLOWDOWN = 0.75
MAX_CROSSING_ROUNDS = 3
#: A prediction is trusted only if its reduced loop is at a force limit on at most this share of the
#: steps outside the crossing bands: near the limits the modified controller's clipping switches on
#: small differences, and the full plant can lose the path where the reduced one does not. Calibrated
#: against the full plant (docs/predictor_calibration.md, docs/robustness.md §5): below 5 % the set's
#: worst reduced deviation was the full plant's within 0.4 %; the first disagreement on reaching the
#: end came at 15.6 %. (1 % until 0.3.0.dev4.)
MAX_SATURATED_OUTSIDE = 0.05


@dataclasses.dataclass
class Crossing:
    """One singular crossing of the robust plan."""

    s: float
    sdot: float
    predicted_deviation: float  # m, worst over the members, in the band's window
    band: tuple[float, float]
    worst_member: Optional[Member]

    def as_dict(self) -> dict:
        return {"s": self.s, "sdot": self.sdot, "predicted_deviation": self.predicted_deviation,
                "band": list(self.band), "worst_member": None if self.worst_member is None else self.worst_member.as_dict()}


@dataclasses.dataclass
class RobustResult:
    """The robust verdict with the plan and predictions behind it."""

    robust_trackable: bool
    reason: str
    tolerance: float
    uncertainty: UncertaintySet
    members: list[Member]
    crossings: list[Crossing]
    predictions: list[PredictedRun]
    trajectory: Optional[PhaseTrajectory]
    reserve: float
    verification: Optional[Verification]
    timings: dict
    failure_s: Optional[float] = None
    #: The control rate (Hz) the deviations are predicted for: the rig's, which the plan holds at.
    control_rate: float = CONTROL_RATE

    @property
    def worst(self) -> Optional[PredictedRun]:
        if not self.predictions:
            return None
        return max(self.predictions, key=lambda p: (not p.reached_end, p.predicted_deviation))

    @property
    def predicted_deviation(self) -> float:
        worst = self.worst
        return float("nan") if worst is None else worst.predicted_deviation

    def __repr__(self) -> str:
        return (f"RobustResult(robust_trackable={self.robust_trackable}, reason={self.reason!r}, "
                f"predicted={self.predicted_deviation * 1e3:.3g} mm, tolerance={self.tolerance * 1e3:g} mm)")

    def as_dict(self) -> dict:
        worst = self.worst
        return {
            "robust_trackable": self.robust_trackable, "reason": self.reason, "tolerance": self.tolerance,
            "control_rate": self.control_rate,
            "failure_s": self.failure_s, "uncertainty": self.uncertainty.as_dict(), "members": len(self.members),
            "predicted_deviation": None if self.worst is None else self.predicted_deviation,
            "crossings": [c.as_dict() for c in self.crossings],
            "worst_member": None if worst is None else worst.member.as_dict(),
            "reserve": self.reserve,
            "duration": None if self.trajectory is None else self.trajectory.duration,
            "member_predictions": [p.as_dict() for p in self.predictions],
            "nominal_trackable": None if self.verification is None else self.verification.trackable,
            "timings_s": self.timings,
        }


def _crossings(dynamics: RobustPathDynamics, trajectory: PhaseTrajectory, predictions: list[PredictedRun]
               ) -> list[Crossing]:
    out = []
    for band in dynamics.bands:
        window = band.s_range
        values = [(p.window_max(*window), p) for p in predictions]
        value, worst = max(values, key=lambda v: v[0]) if values else (0.0, None)
        sdot = float(np.sqrt(max(np.interp(band.singular_s, trajectory.s, trajectory.sdot**2), 0.0)))
        out.append(Crossing(band.singular_s, sdot, value, band.s_range, None if worst is None else worst.member))
    return out


def _trusted(p: PredictedRun) -> bool:
    """A prediction that reached the end with its reduced loop off the force limits outside the
    crossing bands (isolated steps at bang-bang switches aside)."""
    return p.reached_end and p.saturated_outside_bands <= MAX_SATURATED_OUTSIDE


def _accepted(p: PredictedRun, tolerance: float) -> bool:
    """A member's prediction meets the tolerance, and is trusted."""
    return _trusted(p) and p.predicted_deviation <= tolerance


def _worst(predictions: list[PredictedRun], tolerance: float) -> PredictedRun:
    """The worst member: a refused one before any accepted one, then by predicted deviation."""
    return max(predictions, key=lambda p: (not _accepted(p, tolerance), p.predicted_deviation))


def _plan(robot, path, uset, members, reserve, limits, grid_points, progress, shared):
    """One design's time-optimal plan; ``shared`` (one per robust plan) keeps the parametrisation,
    the first plan's nodes and the self-check's exact samples, so later designs sample none of them
    again."""
    if uset.is_nominal:  # the verifier's own model: today's planner with the reserve as its margin
        trajectory = plan_time_optimal(robot, path, grid_points, reserve, progress=progress)
        if "nominal" not in shared:
            from ..analysis.phase_plane import build_phase_plane
            from ..path_dynamics import PathDynamics
            from .parameter_model import parametric_nodes

            plane = build_phase_plane(PathDynamics(robot, path), grid_points, singular_refinement=SINGULAR_REFINEMENT)
            shared["nominal"] = (_NominalDesign(list(plane.coefficients)), parametric_nodes(robot, plane.coefficients))
        design, pn = shared["nominal"]
        return trajectory, design, pn
    holder: dict = {}
    cache = shared.setdefault("parametric", {})

    def make(fraction):
        d = reserved_robust_dynamics(robot, path, uset, fraction + reserve, members, limits, cache)
        holder["dynamics"] = d
        return d

    nodes = shared.get("plane")
    if "check_samples" not in shared:  # the self-check's exact samples, shared by the designs
        from ..path_dynamics import PathDynamics
        from ..trajectory.check import CoefficientCache

        shared["check_samples"] = CoefficientCache(PathDynamics(robot, path))
    trajectory = plan_time_optimal(robot, path, grid_points, 0.0, progress=progress, make_dynamics=make,
                                   nodes_from=nodes, coefficient_cache=shared["check_samples"])
    dynamics = holder["dynamics"]
    if nodes is None:
        shared["plane"] = _first_plane(dynamics, trajectory.meta.get("singular_s", []))
    plane_coefficients = dynamics.parametric
    return trajectory, dynamics, plane_coefficients


@dataclasses.dataclass
class _NominalDesign:
    """What a design needs of its dynamics when the set is the nominal model: nodes, no bands."""

    last_coefficients: list
    bands: list = dataclasses.field(default_factory=list)


def _first_plane(dynamics, singular_s):
    """A plane holding the nodes and coefficients the planner sampled (for ``nodes_from``)."""
    from ..analysis.phase_plane import PhasePlane
    from ..feasibility.canonical import DEFAULT_SDOT_UPPER_BOUND

    coefficients = dynamics.last_coefficients
    s = np.array([c.s for c in coefficients])
    side = np.array([c.side for c in coefficients])
    empty = np.zeros(s.size)
    return PhasePlane(dynamics, s, side, coefficients, [], empty, empty, list(singular_s), DEFAULT_SDOT_UPPER_BOUND)


def _evaluate(robot, path, uset, members, reserve, limits, grid_points, tolerance, progress, shared, check=None,
              rate: float = CONTROL_RATE):
    """(ok, trajectory, dynamics, predictions, worst_s) for one design, or raises TrajectoryError.

    Planned in the robust set of ``members``; the deviations are predicted at the control ``rate``
    for ``check`` (default the same members; a widened planning set is checked on the members of the
    set asked about)."""
    trajectory, dynamics, pn = _plan(robot, path, uset, members, reserve, limits, grid_points, progress, shared)
    nominal = dynamics.last_coefficients
    bands = [b.s_range for b in dynamics.bands]
    predictions = predict_members(pn, nominal, path, trajectory, members if check is None else check,
                                  tolerance=tolerance, bands=bands, rate=rate)
    ok = all(_accepted(p, tolerance) for p in predictions)
    worst = _worst(predictions, tolerance)
    worst_s = float(worst.s[int(np.argmax(worst.deviation))]) if worst.deviation.size else path.s_start
    return ok, trajectory, dynamics, predictions, worst_s


def robust_design(robot: ClosedChainRobot, path: Path, uset: UncertaintySet, reserve: float,
                  grid_points: int = 1000, tolerance: float = DEFAULT_TOLERANCE,
                  members: Optional[list[Member]] = None, shared: Optional[dict] = None,
                  rate: float = CONTROL_RATE) -> tuple[PhaseTrajectory, list[PredictedRun]]:
    """One design of :func:`robust_plan`'s reserve search, on its own: the fastest plan in the robust
    feasible set of ``members`` (default the vertices) with feedback reserve ``reserve`` (a share of
    the actuator range, no crossing-speed caps), and each member's predicted run. Raises
    TrajectoryError when no such plan exists. Pass the same ``shared`` dict to designs of one
    robot, path and set to sample the parametrisation once (as the search does). ``rate``: the
    control rate (Hz) the runs are predicted at."""
    rate = check_control_rate(rate, "control rate", UncertaintyError)
    if not (0.0 <= reserve <= MAX_RESERVE):
        raise UncertaintyError(f"reserve {reserve!r} must be in [0, {MAX_RESERVE:g}]")
    members = list(members) if members is not None else uset.vertices()
    _, trajectory, _, predictions, _ = _evaluate(robot, path, uset, members, float(reserve), {}, grid_points,
                                                 tolerance, None, {} if shared is None else shared, rate=rate)
    return trajectory, predictions


@dataclasses.dataclass
class _Search:
    """What one reserve search found (see :func:`_reserve_search`)."""

    best: Optional[tuple]  # (trajectory, dynamics, predictions, reserve) of the smallest reserve that works
    failed_plan: Optional[tuple[float, str]]  # (smallest reserve with no plan, why)
    failed_prediction: Optional[tuple[float, PredictedRun]]  # (largest reserve too small, its worst)
    limits: dict  # the crossing-speed caps in force at the end
    crossings: list = dataclasses.field(default_factory=list)  # the best plan's crossings

    def portable(self) -> "_Search":
        """This search without the best plan's path dynamics (robot and rows: not sent between
        processes; its crossings are kept)."""
        best = None if self.best is None else (self.best[0], None, self.best[2], self.best[3])
        return dataclasses.replace(self, best=best)


def _reserve_search(robot, path, plan_set: UncertaintySet, plan_members: list[Member], check: list[Member],
                    tolerance: float, grid_points: int, progress, shared: dict,
                    missed: Optional[Callable[[], None]] = None, rate: float = CONTROL_RATE) -> _Search:
    """The smallest feedback reserve whose plan in ``plan_members``' robust set has every trusted
    predicted deviation of ``check`` within the tolerance (secant search, :func:`_next_reserve`).
    ``missed()`` is called after each design that planned but missed the tolerance while none had
    worked yet (from then on a widened search may be needed: :class:`_WidenedSearches`)."""
    limits: dict[int, tuple[float, float]] = {}
    best = None
    failed_plan: Optional[tuple[float, str]] = None
    failed_prediction: Optional[tuple[float, PredictedRun]] = None
    bad: list[tuple[float, float]] = []  # (reserve, worst predicted deviation; large if untrusted)
    best_value = np.inf

    def design(reserve: float):
        """Evaluate one reserve (slowing a crossing first if the worst deviation lies in its band)."""
        nonlocal limits
        ok, trajectory, dynamics, predictions, worst_s = _evaluate(
            robot, path, plan_set, plan_members, reserve, limits, grid_points, tolerance, progress, shared, check,
            rate)
        rounds = 0
        while not ok and rounds < MAX_CROSSING_ROUNDS:
            band = _band_at(dynamics, worst_s)
            if band is None:
                break
            index, b = band
            current = float(np.interp(b.singular_s, trajectory.s, trajectory.sdot))
            trial = dict(limits)
            trial[index] = (trial.get(index, (0.0, np.inf))[0], (CROSSING_SLOWDOWN * current) ** 2)
            try:
                result = _evaluate(robot, path, plan_set, plan_members, reserve, trial, grid_points, tolerance,
                                   progress, shared, check, rate)
            except TrajectoryError:
                break
            limits = trial
            ok, trajectory, dynamics, predictions, worst_s = result
            rounds += 1
        return ok, trajectory, dynamics, predictions

    reserve = RESERVE_START
    for count in range(MAX_DESIGNS + MAX_CLOSING_DESIGNS):
        if count >= MAX_DESIGNS and best is not None:
            break
        try:
            ok, trajectory, dynamics, predictions = design(reserve)
        except TrajectoryError as exc:
            ok, predictions = None, []
            if failed_plan is None or reserve < failed_plan[0]:
                failed_plan = (reserve, str(exc))
        if ok:
            if best is None or reserve < best[3]:
                best = (trajectory, dynamics, predictions, reserve)
                best_value = max(p.predicted_deviation for p in predictions)
        elif ok is not None:
            if missed is not None and best is None:
                missed()
            worst = _worst(predictions, tolerance)
            value = worst.predicted_deviation if _trusted(worst) else UNTRUSTED_FACTOR * tolerance
            bad.append((reserve, value))
            if failed_prediction is None or reserve > failed_prediction[0]:
                failed_prediction = (reserve, worst)
        reserve = _next_reserve(bad, (best[3], best_value) if best else None,
                                failed_plan[0] if failed_plan else None, tolerance)
        if reserve is None:
            break
    crossings = _crossings(best[1], best[0], best[2]) if best is not None else []
    return _Search(best, failed_plan, failed_prediction, limits, crossings)


def _state_copy(state: tuple) -> tuple:
    """A widened search's state with its robot, path and shared samples deep-copied together (the
    samples refer to the robot), or the state itself when something in it cannot be copied (a search
    run on it then starts the next one from what it left)."""
    import copy

    robot, path, members, tolerance, grid_points, shared, rate = state
    try:
        robot, path, shared = copy.deepcopy((robot, path, shared))
    except Exception:  # noqa: BLE001 (any object that refuses to be copied)
        return state
    return robot, path, members, tolerance, grid_points, shared, rate


def _widened_search(state: tuple, job: tuple, progress=None, copy_state: bool = True):
    """One widened set's reserve search from ``state`` — the robot (its kinematics' warm start) and
    the shared samples (new samples warm-start from them) as the set's own search had them — on a
    copy of it unless ``copy_state`` is false (the state is then used up: a forked process's private
    memory, or the last search run here). Returns the portable search, or the exception it raised
    (re-raised where the widenings are taken in turn)."""
    factor, wider = job
    robot, path, members, tolerance, grid_points, shared, rate = _state_copy(state) if copy_state else state
    try:
        return _reserve_search(robot, path, wider, wider.vertices(), members, tolerance, grid_points, progress,
                               shared, rate=rate).portable()
    except Exception as exc:  # noqa: BLE001 (handed to the caller, raised there in its turn)
        return exc


class _WidenedSearches:
    """The searches on plans for the set widened by each of ``PLANNING_WIDENINGS``, all from one
    state: the one the set's own search had when one of its designs first planned but missed the
    tolerance while none had worked (:meth:`snapshot`, called there) — the moment it becomes
    possible that they are needed. From that moment on they do not depend on what the own search does next, so with a core
    for each and a process that may fork (:func:`~.forked.fork_allowed`) the first widening's search
    starts at once in a process forked there, beside the rest of the own search, and the others in
    processes forked there too that wait until :meth:`outcomes` is asked for. Otherwise the state is
    copied there and the searches run here, one after the other, only when asked for. The same results
    either way, bit for bit; a forked process that dies has its search run here instead, from the
    state as it is then (the same verdict; the last digits may differ). :meth:`close` stops what still
    runs (the own search found a plan, or the caller stopped reading)."""

    def __init__(self, robot, path, uset: UncertaintySet, members: list[Member], tolerance: float,
                 grid_points: int, progress, shared: dict, rate: float = CONTROL_RATE) -> None:
        self.jobs = [(factor, uset.widened(factor)) for factor in PLANNING_WIDENINGS]
        self.state = (robot, path, members, tolerance, grid_points, shared, rate)
        self.progress = progress
        self.taken = False
        self.calls: Optional[list] = None  # one ForkedCall per job, when forked
        self.copied: Optional[tuple] = None  # the state's copy, when run here

    def __repr__(self) -> str:
        where = "not yet" if not self.taken else ("forked" if self.calls is not None else "here")
        return f"_WidenedSearches(factors={[f for f, _ in self.jobs]}, snapshot={where})"

    def snapshot(self) -> None:
        """Fix the state the searches start from (only the first call counts)."""
        import os

        if self.taken:
            return
        self.taken = True
        if min(len(self.jobs), os.cpu_count() or 1) > 1 and forked.fork_allowed():
            calls: list = []
            try:
                for k, job in enumerate(self.jobs):
                    calls.append(forked.ForkedCall(self._forked_search, job, gated=k > 0))
                self.calls = calls
                return
            except OSError:  # no process could start: run here
                for call in calls:
                    call.cancel()
        self.copied = _state_copy(self.state)

    def _forked_search(self, job: tuple):
        return _widened_search(self.state, job, None, copy_state=False)  # (the fork's memory is its own copy)

    def outcomes(self):
        """(factor, widened set, search or exception) for each widening in turn (the caller may stop
        reading early)."""
        self.snapshot()
        if self.calls is not None:
            for call in self.calls[1:]:
                call.start()  # (they run together from here on)
            for job, call in zip(self.jobs, self.calls):
                try:
                    outcome = call.result()
                except forked.ForkedCallLost:  # the process died: this search here, from the state now
                    outcome = _widened_search(self.state, job, self.progress)
                except Exception as exc:  # noqa: BLE001 (raised where the widenings are taken in turn)
                    outcome = exc
                yield job[0], job[1], outcome
        else:
            for k, job in enumerate(self.jobs):
                last = k == len(self.jobs) - 1 and self.copied is not self.state
                yield job[0], job[1], _widened_search(self.copied, job, self.progress, copy_state=not last)

    def close(self) -> None:
        for call in self.calls or ():
            call.cancel()


@gc_paused
def robust_plan(robot: ClosedChainRobot, path: Path, uset: UncertaintySet, tolerance: float = DEFAULT_TOLERANCE,
                grid_points: int = 1000, members: Optional[list[Member]] = None,
                progress: Optional[Callable[[int, int], None]] = None, rate: float = CONTROL_RATE) -> RobustResult:
    """The fastest robust trajectory whose predicted deviation is ≤ ``tolerance`` at every vertex,
    the modified controller running at ``rate`` Hz (forces held over each period: the rig's rate;
    a slower rate leaves more of the crossing to the held forces).

    If no reserve works although plans exist, the search runs again on plans for the set widened by
    each of ``PLANNING_WIDENINGS`` about its centre in turn (:meth:`UncertaintySet.widened`), each
    plan still checked by the predictions of this set's own members: a larger set's slower plan is feasible for every member
    of this one, and this set's own search, which tries only the fastest plan per reserve, can miss it
    (docs/robustness.md §6: the verdict is not monotone in the set without this)."""
    if not (tolerance > 0 and np.isfinite(tolerance)):
        raise UncertaintyError(f"tolerance {tolerance!r} must be a positive length in m")
    rate = check_control_rate(rate, "control rate", UncertaintyError)
    start = time.perf_counter()
    members = list(members) if members is not None else uset.vertices()
    shared: dict = {}
    widened = None if uset.is_nominal else _WidenedSearches(robot, path, uset, members, tolerance, grid_points,
                                                            progress, shared, rate)
    try:
        search = _reserve_search(robot, path, uset, members, members, tolerance, grid_points, progress, shared,
                                 missed=None if widened is None else widened.snapshot, rate=rate)
        planned_for = None
        if search.best is None and search.failed_prediction is not None and widened is not None:
            for factor, wider, again in widened.outcomes():
                if isinstance(again, BaseException):
                    raise again
                if again.best is not None:
                    search, planned_for = again, (factor, wider)
                    break
                if again.failed_prediction is None:  # the widened set has no plan at all: wider ones neither
                    break
    finally:
        if widened is not None:
            widened.close()
    best, failed_plan, failed_prediction, limits = search.best, search.failed_plan, search.failed_prediction, search.limits
    elapsed = {"total": time.perf_counter() - start}
    if best is None:
        parts, failure = [], None
        if failed_prediction is not None:
            reserve, worst = failed_prediction
            k = int(np.argmax(worst.deviation)) if worst.deviation.size else 0
            failure = float(worst.s[k]) if worst.s.size else None
            what = (f"predicted deviation {worst.predicted_deviation * 1e3:.3g} mm" if worst.reached_end
                    else f"the predicted run {worst.reason}")
            if worst.reached_end and worst.predicted_deviation <= tolerance:
                what = f"the predicted run saturates on {worst.saturated_outside_bands:.1%} of its steps outside the bands"
            where = f" near s = {failure:.4g}" if failure is not None else ""
            parts.append(f"with feedback reserve {reserve:.3g}, {what} for {worst.member.describe()}{where}")
        if failed_plan is not None:
            parts.append(f"with reserve {failed_plan[0]:.3g} no plan exists ({failed_plan[1]})")
        reason = "; ".join(parts) if parts else "no reserve keeps the predicted deviation within the tolerance"
        return RobustResult(False, reason, tolerance, uset, members, [], [], None,
                            failed_plan[0] if failed_plan else MAX_RESERVE, None, elapsed, failure, rate)
    trajectory, _, predictions, reserve = best
    trajectory.meta.update({"robust": True, "uncertainty": uset.describe(), "tolerance": tolerance,
                            "control_rate": rate,
                            "feedback_reserve": reserve, "crossing_limits": {str(k): list(v) for k, v in limits.items()},
                            "predicted_deviation": max(p.predicted_deviation for p in predictions),
                            "planned_for": None if planned_for is None else planned_for[1].describe()})
    crossings = search.crossings
    reason = (f"robustly trackable within {tolerance * 1e3:g} mm: predicted deviation "
              f"{max(p.predicted_deviation for p in predictions) * 1e3:.3g} mm over {len(members)} vertices, "
              f"feedback reserve {reserve:.3g}" + ("" if rate == CONTROL_RATE else f", control at {rate:g} Hz")
              + ("" if planned_for is None else f", planned for the set widened ×{planned_for[0]:g} "
                                                f"({planned_for[1].describe()})"))
    return RobustResult(True, reason, tolerance, uset, members, crossings, predictions, trajectory, reserve, None,
                        elapsed, None, rate)


def _next_reserve(bad: list[tuple[float, float]], working: Optional[tuple[float, float]], fail: Optional[float],
                  tolerance: float) -> Optional[float]:
    """The next reserve to try, or None when the search is done.

    ``bad``: (reserve, worst predicted deviation) of designs that plan but miss the tolerance;
    ``working``: (reserve, worst predicted deviation) of the smallest reserve that works; ``fail``: the
    smallest reserve with no plan. The predicted deviation falls about linearly with the reserve, so
    the next try is the secant's estimate of where it meets 0.99 T (regula falsi once bracketed), kept
    inside the bracket with a quarter of it as margin; without two points, a step of 0.15 or halving.
    """
    target = 0.99 * tolerance
    ok = None if working is None else working[0]
    low = max((r for r, _ in bad), default=None)
    high = ok if ok is not None else (fail if fail is not None else MAX_RESERVE + RESERVE_RESOLUTION)
    if low is None:
        if ok is not None and ok >= RESERVE_RESOLUTION:
            return 0.0 if ok <= RESERVE_START + 1e-9 and 0.0 not in [r for r, _ in bad] else 0.5 * ok
        if ok is None and fail is not None and fail >= RESERVE_RESOLUTION:
            return 0.5 * fail
        return None
    if high - low < RESERVE_RESOLUTION:
        return None
    trusted = sorted((r, v) for r, v in bad if v < UNTRUSTED_FACTOR * tolerance)
    guess = None
    if trusted and working is not None and trusted[-1][0] == low:
        (r0, v0), (r1, v1) = trusted[-1], working
        if v1 < v0:
            guess = r0 + (v0 - target) * (r1 - r0) / (v0 - v1)
    elif len(trusted) >= 2:
        (r0, v0), (r1, v1) = trusted[-2], trusted[-1]
        if v1 < v0:
            guess = r1 + (v1 - target) * (r1 - r0) / (v0 - v1)
    if guess is None:
        guess = 0.5 * (low + high) if high <= MAX_RESERVE else low + 0.15
    margin = 0.25 * (high - low) if high <= MAX_RESERVE else 0.0
    guess = min(max(guess, low + max(margin, 0.5 * RESERVE_RESOLUTION)), min(high - max(margin, 0.5 * RESERVE_RESOLUTION), MAX_RESERVE))
    return float(guess) if guess > low else None


def _band_at(dynamics: Optional[RobustPathDynamics], s: float) -> Optional[tuple[int, CrossingBand]]:
    if dynamics is None:
        return None
    for index, band in enumerate(dynamics.bands):
        lo, hi = band.s_range
        if lo <= s <= hi:
            return index, band
    return None


def robust_verify(robot: ClosedChainRobot, path: Path, uset: UncertaintySet, tolerance: float = DEFAULT_TOLERANCE,
                  grid_points: int = 1000, progress: Optional[Callable[[int, int], None]] = None,
                  rate: float = CONTROL_RATE) -> RobustResult:
    """Robustly trackable within ``tolerance`` with the controller at ``rate`` Hz: the robust plane's
    13-step verdict, then a robust plan."""
    rate = check_control_rate(rate, "control rate", UncertaintyError)
    start = time.perf_counter()
    if uset.is_nominal:
        verification = verify_path(robot, path, grid_points, progress=progress)
        if not verification.trackable:
            return RobustResult(False, verification.reason, tolerance, uset, uset.vertices(), [], [], None, 0.0,
                                verification, {"total": time.perf_counter() - start},
                                None if verification.failure_s is None else verification.failure_s[0], rate)
        result = robust_plan(robot, path, uset, tolerance, grid_points, progress=progress, rate=rate)
        result.verification = verification
        return result
    dynamics = RobustPathDynamics(robot, path, uset)
    verification = verify_dynamics(dynamics, grid_points, progress=progress, reachability=False)
    if not verification.trackable:
        failure = None if verification.failure_s is None else verification.failure_s[0]
        return RobustResult(False, f"not trackable by every vertex of the set: {verification.reason}", tolerance,
                            uset, dynamics.members, [], [], None, 0.0, verification,
                            {"total": time.perf_counter() - start}, failure, rate)
    result = robust_plan(robot, path, uset, tolerance, grid_points, dynamics.members, progress, rate)
    result.verification = verification
    result.timings["verify"] = verification.timings.get("total", 0.0)
    result.timings["total"] = time.perf_counter() - start
    return result


#: ``robust_limit`` stops once the bracket [trackable, refused] is this narrow (ratio high / low): the
#: reported limit is then the verdict's threshold to 2 %, and 1.25 × it lies beyond a refused bound.
LIMIT_RATIO = 1.02


@dataclasses.dataclass
class RobustLimit:
    """What :func:`robust_limit` found: ``limit`` (kg, or a mass scale) is trackable, ``refused_from``
    the smallest value found refused (None when even ``upper`` is trackable), ``at_limit`` and
    ``beyond`` (1.25 × the limit) the verdicts."""

    parameter: str
    limit: float
    refused_from: Optional[float]
    at_limit: RobustResult
    beyond: RobustResult

    def __repr__(self) -> str:
        above = "none found" if self.refused_from is None else f"{self.refused_from:.4g}"
        return (f"RobustLimit({self.parameter} {self.limit:.4g}, refused from {above}, "
                f"1.25× {'trackable' if self.beyond.robust_trackable else 'refused'})")


def robust_limit(robot: ClosedChainRobot, path: Path, uset: UncertaintySet, parameter: str,
                 tolerance: float = DEFAULT_TOLERANCE, upper: Optional[float] = None, steps: int = 12,
                 grid_points: int = 1000, progress=None, rate: float = CONTROL_RATE) -> RobustLimit:
    """The largest ``payload`` (kg) or ``mass-scale`` upper bound keeping the path robustly trackable.

    Bisection on the verdict of :func:`robust_verify` over [current upper bound, ``upper``]
    (default: 20 kg, or a mass scale of 2), at most ``steps`` halvings, stopping once the refused
    bound is within ``LIMIT_RATIO`` (2 %) of the trackable one — so that 1.25 × the limit lies beyond a
    refused bound. (With a 1.2× bracket the Stewart path's limit came out 47.7 kg where the verdict
    then turned at 49.2 kg.) ``rate``: the control rate (Hz) every verdict predicts for.
    """
    if parameter not in ("payload", "mass-scale"):
        raise UncertaintyError(f"limits: unknown parameter {parameter!r} (payload or mass-scale)")
    base = uset.payload_mass[1] if parameter == "payload" else uset.mass_scale[1]
    top = float(upper if upper is not None else (20.0 if parameter == "payload" else 2.0))
    if not top > base:
        raise UncertaintyError(f"limits: --upper {top:g} must exceed the set's current bound {base:g}")
    first = robust_verify(robot, path, uset, tolerance, grid_points, progress, rate)
    if not first.robust_trackable:
        raise RobustAnalysisError(f"the path is not robustly trackable even at {parameter} {base:g}: {first.reason}")
    lo, hi, best = base, top, first
    top_result = robust_verify(robot, path, uset.scaled(parameter, top), tolerance, grid_points, progress, rate)
    if top_result.robust_trackable:
        lo, best = top, top_result
    else:
        for _ in range(int(steps)):
            if lo > 0 and hi <= LIMIT_RATIO * lo:
                break
            mid = 0.5 * (lo + hi)
            result = robust_verify(robot, path, uset.scaled(parameter, mid), tolerance, grid_points, progress, rate)
            if result.robust_trackable:
                lo, best = mid, result
            else:
                hi = mid
    beyond_value = 1.25 * lo if lo > 0 else 0.5 * hi
    beyond = robust_verify(robot, path, uset.scaled(parameter, beyond_value), tolerance, grid_points, progress, rate)
    return RobustLimit(parameter, lo, None if lo == top else hi, best, beyond)
