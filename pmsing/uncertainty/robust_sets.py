"""Robust feasible sets: the (s̈, ṡ²) polygons feasible for every member of an uncertainty set.

For fixed (s, s̈, ṡ) a member's required force y = a u + c w + g + e ṡ (u = s̈, w = ṡ²) is affine in
its parameters and the producible forces J·[τ_min, τ_max] are convex, so the robust set is the
intersection of the vertex members' polygons (exact; :mod:`.uncertainty_file`). Each polygon is
pmsing's exact canonical form (:mod:`pmsing.feasibility.canonical`); the intersection is their rows
stacked, and every downstream query (UVC, LVC, boundary curves, both verdicts, the planner) works
on it unchanged.

Damping. The term e ṡ is not linear in w = ṡ². Each damped member's rows are computed twice, with
g and with g + e; since normalisation and elimination depend on a, c and J only, the rows
correspond one to one and γ = q(g) − q(g + e) is each row's coefficient of ṡ, exactly. Queries at a
given w (the boundary curves' s̈ bounds) use α u + β w + γ √w ≤ q exactly (``Rows.exact``); queries
over w (UVC, LVC, switching points) use the tangent bound γ√w ≤ γ (w + w₀)/(2√w₀) for γ > 0 and
γ√w ≤ 0 for γ < 0, an inner approximation exact at w = w₀, with w₀ the robust UVC itself
(``DAMPING_ITERATIONS`` fixed-point rounds).

Singular crossings. At a force singularity each member's polygon is a segment on which
n₀ᵀ y = 0 (n₀ the singular direction), and members with different imbalances have disjoint segments:
an exact crossing is feasible for isolated members only. Around each singular position pmsing
therefore finds the *band* of nodes where the robust polygon is empty while the nominal one is not,
widens it by ``BAND_WIDENING``, and there intersects the members' polygons with the singular
component of each member's force replaced by the nominal's: the regular directions stay robust, and
the unbalanced force n₀ᵀ(y_m − y_nom) becomes a deviation that :mod:`.deviation` predicts.
Inside a band the UVC is also capped by the straight line between the robust UVC's values just
outside its ends (the 13-step procedure knows UVC discontinuities only at path breakpoints).
``crossing_limits`` add rows w ≤ w_hi (and w ≥ w_lo) on a band's nodes: a crossing speed the
planner chose for the predicted deviation.
"""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

import numpy as np

from ..feasibility.canonical import Rows, fast_rows, rows_at, slab_rows_arrays, w_intervals
from ..model import ClosedChainRobot
from ..path.base import Path
from ..path_dynamics import PathDynamics
from ..stacked_list import StackedList, stacked_field
from .parameter_model import ParametricNodes, parametric_nodes
from .uncertainty_file import Member, UncertaintySet, check_names, combine

#: Fixed-point rounds for the damping linearisation point w₀ (the robust UVC).
DAMPING_ITERATIONS = 1
#: w₀ is at least this fraction of the nominal UVC (the tangent bound needs w₀ > 0).
DAMPING_W0_FLOOR = 1e-4
#: A band of empty robust polygons is widened to at least this factor of its width in s ...
BAND_WIDENING = 2.0
#: ... and on until the robust UVC is again at least this fraction of its median ratio to the nominal UVC.
BAND_RATIO = 0.8
#: ... but never beyond this factor of the empty stretch's width.
BAND_MAX_WIDENING = 4.0
#: An empty robust stretch counts as a singular crossing's band only if σ_min/σ_max of J falls below
#: this inside it; elsewhere it is a robust failure of the path.
BAND_SIGMA_RATIO = 0.05


@dataclasses.dataclass
class CrossingBand:
    """The band around one singular position (node indices are the plane's)."""

    singular_s: float
    first: int  # first node of the widened band
    last: int  # last node
    s_range: tuple[float, float]
    empty_range: tuple[float, float]  # where the robust polygon itself is empty
    #: ṡ² of the robust UVC just outside the band's ends: inside, the UVC is capped by the straight
    #: line between them, so that the relaxed band does not open a jump up and down in the UVC
    #: (the 13-step procedure knows discontinuities only at path breakpoints).
    edge_w: tuple[float, float] = (np.inf, np.inf)

    def cap(self, s: float) -> float:
        lo, hi = self.s_range
        if not (np.isfinite(self.edge_w[0]) and np.isfinite(self.edge_w[1])) or hi <= lo:
            return min(self.edge_w)
        t = min(max((s - lo) / (hi - lo), 0.0), 1.0)
        return (1.0 - t) * self.edge_w[0] + t * self.edge_w[1]

    def as_dict(self) -> dict:
        return {"s": self.singular_s, "band": list(self.s_range), "empty": list(self.empty_range)}


_BOUND_ROWS = 4  # every canonical row set ends with w ≥ 0, w ≤ ṡ_ub², s̈ ≤ cap, −s̈ ≤ cap (normalised)


def _stack(rows_list: Sequence[list[Rows]], count: int) -> list[Rows]:
    """Per node, the intersection of the sets' rows, stacked; the bound rows, the same in every set,
    kept once. If any set has rows with a √w term, the node's ``exact`` rows are every set's exact
    rows (γ = 0 for the others)."""
    out: list = [None] * count
    groups: dict = {}
    for k in range(count):
        key = tuple((rows[k].q.shape, None if rows[k].exact is None else rows[k].exact[1].shape) for rows in rows_list)
        groups.setdefault(key, []).append(k)
    for members in groups.values():
        # Nodes whose sets have one row structure each: one concatenation per set for all of them.
        stacked = _stack_uniform([[rows[k] for k in members] for rows in rows_list], len(members))
        for j, k in enumerate(members):
            out[k] = stacked[j]
    return out


def _stack_uniform(rows_list: Sequence[list[Rows]], count: int) -> list[Rows]:
    """:func:`_stack` with one concatenation per set, for nodes where within each set every node has
    the same row count and either every node or no node has exact rows (of one count)."""
    P_parts, q_parts, exact_parts = [], [], []
    any_exact = any(rows[0].exact is not None for rows in rows_list)
    for i, rows in enumerate(rows_list):
        keep = slice(None) if i == 0 else slice(None, -_BOUND_ROWS)
        P_parts.append(np.array([r.P for r in rows])[:, keep])
        q_parts.append(np.array([r.q for r in rows])[:, keep])
        if any_exact:
            if rows[0].exact is None:
                P_e, q_e = P_parts[-1], q_parts[-1]
                g_e = np.zeros(q_e.shape)
            else:
                P_e = np.array([r.exact[0] for r in rows])[:, keep]
                q_e = np.array([r.exact[1] for r in rows])[:, keep]
                g_e = np.array([r.exact[2] for r in rows])[:, keep]
            exact_parts.append((P_e, q_e, g_e))
    P, q = np.concatenate(P_parts, axis=1), np.concatenate(q_parts, axis=1)
    if any_exact:
        P_e = np.concatenate([e[0] for e in exact_parts], axis=1)
        q_e = np.concatenate([e[1] for e in exact_parts], axis=1)
        g_e = np.concatenate([e[2] for e in exact_parts], axis=1)
    singular = np.any([[r.singular for r in rows] for rows in rows_list], axis=0).tolist()
    first = rows_list[0]
    return [Rows(P=P[k], q=q[k], singular=singular[k], sigma_ratio=first[k].sigma_ratio,
                 exact=(P_e[k], q_e[k], g_e[k]) if any_exact else None) for k in range(count)]


@dataclasses.dataclass
class _SetRows:
    """One row set at the nodes of a batch: stacked arrays at the ``fast`` nodes (square, well
    conditioned J: Algorithm II's slabs, 2 n_a + 4 rows each), :class:`Rows` at the others.

    ``exact``: (P_e, q_e, γ) stacked at the fast nodes for a damped set (rows α u + β w + γ √w ≤ q_e;
    P, q are then the tangent-bounded linear rows)."""

    fast: np.ndarray
    P: np.ndarray
    q: np.ndarray
    ratios: list
    others: dict
    exact: Optional[tuple] = None


def _stack_sets(sets: Sequence[_SetRows], count: int) -> list[Rows]:
    """Per node, the intersection of the sets' rows (:func:`_stack`'s rules): one concatenation per
    set for all fast nodes, the other nodes one by one."""
    out: list = [None] * count
    fast = sets[0].fast
    if not all(s.fast is fast or np.array_equal(s.fast, fast) for s in sets):
        raise AssertionError("row sets of one batch on different fast nodes")  # pragma: no cover (one J)
    if fast.size:
        keep = slice(None, -_BOUND_ROWS)
        P = np.concatenate([sets[0].P] + [s.P[:, keep] for s in sets[1:]], axis=1)
        q = np.concatenate([sets[0].q] + [s.q[:, keep] for s in sets[1:]], axis=1)
        exact = None
        if any(s.exact is not None for s in sets):
            parts = [s.exact if s.exact is not None else (s.P, s.q, np.zeros(s.q.shape)) for s in sets]
            exact = tuple(np.concatenate([parts[0][m]] + [part[m][:, keep] for part in parts[1:]], axis=1)
                          for m in range(3))
        ratios = sets[0].ratios
        for j, k in enumerate(fast.tolist()):
            out[k] = fast_rows(P[j], q[j], False, ratios[j],
                               None if exact is None else (exact[0][j], exact[1][j], exact[2][j]))
    slow = list(sets[0].others)
    if slow:  # the other nodes' rows, stacked by :func:`_stack` (grouped by row structure)
        for k, rows in zip(slow, _stack([[s.others[k] for k in slow] for s in sets], len(slow))):
            out[k] = rows
    elif fast.size == count:  # every node fast: the rows' P, q are rows of these arrays (for w_intervals)
        out = StackedList(out)
        out.stacked = {"P": P, "q": q}
    return out


class RobustPathDynamics(PathDynamics):
    """Path dynamics whose rows are the intersection over an uncertainty set's members.

    ``members``: the vertices (or any finite set); ``crossing_limits``: {band index: (w_lo, w_hi)}.
    After a plane is built, ``bands`` holds its crossing bands and ``parametric`` its parametrisation.
    """

    def __init__(self, robot: ClosedChainRobot, path: Path, uset: UncertaintySet,
                 members: Optional[Sequence[Member]] = None, cache: Optional[dict] = None) -> None:
        super().__init__(robot, path)
        check_names(uset, robot)
        self.uset = uset
        self.members = combine(members if members is not None else uset.vertices())
        self.crossing_limits: dict[int, tuple[float, float]] = {}
        self.bands: list[CrossingBand] = []
        self.parametric: Optional[ParametricNodes] = None
        #: Parametrisations by node set, shared between dynamics of one robust plan (``cache``).
        self._cache = cache if cache is not None else {}
        self._work: Optional[ClosedChainRobot] = None
        #: The nominal coefficients of the last plane's nodes (the deviation predictor's controller model).
        self.last_coefficients: list = []
        self._w0: tuple[np.ndarray, np.ndarray] = (np.zeros(1), np.zeros(1))
        self.robust_w_unrelaxed: Optional[np.ndarray] = None
        #: (rows, their [w_min, w_max]) of the last :meth:`rows` call.
        self._limits: Optional[tuple[list, np.ndarray]] = None

    def __repr__(self) -> str:
        return f"RobustPathDynamics(robot={self.robot.name!r}, path={self.path!r}, members={len(self.members)})"

    def _parametric(self, coefficients) -> ParametricNodes:
        key = (len(coefficients), tuple((c.s, c.side) for c in coefficients))
        if key not in self._cache:
            names = [name for name, _ in self.uset.joint_damping]
            self._cache.clear()  # one node set at a time
            self._cache[key] = parametric_nodes(self.robot, coefficients, names)
        self.parametric = self._cache[key]
        return self.parametric

    def _member_sets(self, pn: ParametricNodes, w0: np.ndarray, nominal=None) -> list[tuple[np.ndarray, ...]]:
        """(a, c, g, e, derating) per row set: e is the damping force per unit ṡ (None: undamped).

        ``nominal``: the nodes' own (a, c, g), used for a member equal to the verifier's model, so a
        zero-width set reproduces its rows bit for bit."""
        sets = []
        undamped: dict = {}  # (π direction, derating) → (|π|, member)
        straddle = bool(np.all(self.tau_min <= 0.0) and np.all(self.tau_max >= 0.0))
        for m in self.members:
            if m.has_damping:
                a, c, g, e = pn.coefficients(m)
                sets.append((a, c, g, e, m.derating))
                continue
            # Undamped members whose π differ by a factor k ≥ 1 need τ ∈ [τ_min, τ_max]/k for the
            # same row directions: only the largest k of each direction binds (limits around 0).
            pi = pn.member_pi(m)
            size = float(np.linalg.norm(pi))
            key = (tuple(np.round(pi / size, 12)) if straddle and size > 0 else pi.tobytes(), m.derating)
            if key not in undamped or size > undamped[key][0]:
                undamped[key] = (size, m)
        for _, m in undamped.values():
            a, c, g, _ = pn.coefficients(m)
            if nominal is not None and dataclasses.replace(m, derating=1.0) == Member():
                a, c, g = nominal
            sets.insert(0, (a, c, g, None, m.derating))
        return sets

    def _rows_for(self, sets, J, tau_min, tau_max, sdot_upper_bound, w0: np.ndarray) -> list[Rows]:
        """Each set's rows at every node, stacked per node (see :meth:`_set_rows`)."""
        return _stack_sets(self._set_rows(sets, J, tau_min, tau_max, sdot_upper_bound, w0), J.shape[0])

    def _set_rows(self, sets, J, tau_min, tau_max, sdot_upper_bound, w0: np.ndarray) -> list[_SetRows]:
        """Each set's rows at every node: :meth:`_exact_rows`, then the damped sets' tangent bound at
        w₀ (:func:`_tangent_rows`)."""
        return _tangent_rows(self._exact_rows(sets, J, tau_min, tau_max, sdot_upper_bound), w0)

    def _exact_rows(self, sets, J, tau_min, tau_max, sdot_upper_bound) -> list:
        """Per set, its rows at every node (:class:`_SetRows`); for a damped set (e not None) the pair
        (rows with g, rows with g + e). All sets in one batched call; nothing here depends on w₀.

        The rows of a pair correspond one to one (the normalisation and the elimination depend on a,
        c and J only), so γ = q(g) − q(g + e) is each row's coefficient of ṡ, exactly."""
        count = J.shape[0]
        lo, hi = np.asarray(tau_min, dtype=float), np.asarray(tau_max, dtype=float)
        if lo.ndim == 1:
            lo, hi = np.broadcast_to(lo, (count, lo.size)), np.broadcast_to(hi, (count, hi.size))
        blocks = []  # (a, c, g, derating) per batched block
        for a, c, g, e, d in sets:
            blocks.append((a, c, g, d))
            if e is not None:
                blocks.append((a, c, g + e, d))
        A, C, G = (np.concatenate([b[m] for b in blocks]) for m in range(3))
        LO, HI = np.concatenate([b[3] * lo for b in blocks]), np.concatenate([b[3] * hi for b in blocks])
        idx, P, q, ratios = slab_rows_arrays(A, C, G, J, LO, HI, sdot_upper_bound, repeats=len(blocks))
        # Which nodes are fast depends on J only: the same nodes in every block.
        fast = idx[idx < count]
        if idx.size != fast.size * len(blocks):
            raise AssertionError("the fast path differs between blocks of one J")  # pragma: no cover
        slow_mask = np.ones(count, dtype=bool)
        slow_mask[fast] = False
        slow = np.flatnonzero(slow_mask).tolist()
        per_block = []
        for b in range(len(blocks)):
            part = slice(b * fast.size, (b + 1) * fast.size)
            others = {k: rows_at(A[b * count + k], C[b * count + k], G[b * count + k], J[k], LO[b * count + k],
                                 HI[b * count + k], sdot_upper_bound) for k in slow}
            per_block.append(_SetRows(fast, P[part], q[part], ratios[part], others))
        per_set, i = [], 0
        for *_, e, _ in sets:
            if e is None:
                per_set.append(per_block[i])
                i += 1
            else:
                per_set.append((per_block[i], per_block[i + 1]))
                i += 2
        return per_set

    def rows(self, coefficients, tau_min, tau_max, sdot_upper_bound) -> list[Rows]:
        pn = self._parametric(coefficients)
        self.last_coefficients = list(coefficients)
        nominal_rows = super().rows(coefficients, tau_min, tau_max, sdot_upper_bound)
        w_nom = w_intervals(nominal_rows)
        floor = DAMPING_W0_FLOOR * np.nanmax(np.where(np.isfinite(w_nom[:, 1]), w_nom[:, 1], 0.0), initial=1.0)
        w0 = np.where(np.isnan(w_nom[:, 1]), floor, np.maximum(w_nom[:, 1], floor))
        damped = any(m.has_damping for m in self.members)
        nominal = tuple(stacked_field(coefficients, k, lambda k=k: np.array([getattr(c, k) for c in coefficients]))
                        for k in "acg")
        sets = self._member_sets(pn, w0, nominal)
        plain = [x for x in sets if x[3] is None]
        plain_rows = self._set_rows(plain, pn.J, tau_min, tau_max, sdot_upper_bound, w0) if plain else []
        # Undamped sets do not depend on w₀, nor do the damped sets' exact rows: computed once, and
        # each round redoes only the tangent bound at the new w₀.
        damped_exact = self._exact_rows([x for x in sets if x[3] is not None], pn.J, tau_min, tau_max,
                                        sdot_upper_bound) if damped else []
        for _ in range(DAMPING_ITERATIONS + 1 if damped else 1):
            damped_rows = _tangent_rows(damped_exact, w0)
            rows = _stack_sets(plain_rows + damped_rows, len(coefficients))
            w = w_intervals(rows)
            w0 = np.where(np.isnan(w[:, 1]), w0, np.maximum(w[:, 1], floor))
        self._w0 = (pn.s.copy(), w0.copy())
        self.robust_w_unrelaxed = w
        self.bands = self._bands(pn, w, w_nom)
        if self.bands:
            # Only the bands' nodes need the relaxed rows.
            idx = np.concatenate([np.arange(b.first, b.last + 1) for b in self.bands])
            a0, c0, g0 = (x[idx] for x in nominal)
            n0 = np.linalg.svd(pn.J[idx])[0][:, :, -1]  # each node's weak direction, one stacked SVD
            local = _subset(sets, idx)
            lo, hi = (np.asarray(t)[idx] if np.ndim(t) == 2 else t for t in (tau_min, tau_max))
            relaxed_band = self._rows_for(_relaxed_sets(local, n0, a0, c0, g0), pn.J[idx], lo, hi, sdot_upper_bound,
                                          w0[idx])
            relaxed = dict(zip(idx.tolist(), relaxed_band))
            w_relaxed = np.full(len(coefficients), np.nan)
            w_relaxed[idx] = w_intervals(relaxed_band)[:, 1]
            for index, band in enumerate(self.bands):
                band.edge_w = _edge_speeds(band, pn.s, w[:, 1], w_relaxed)
                w_lo, w_hi = self.crossing_limits.get(index, (0.0, np.inf))
                nodes = list(range(band.first, band.last + 1))
                highs = [min(w_hi, band.cap(s_k)) for s_k in pn.s[band.first:band.last + 1].tolist()]
                for k, capped in zip(nodes, _with_speed_rows_many([relaxed[k] for k in nodes], w_lo, highs)):
                    rows[k] = capped
            # The plane's velocity limits: the last round's, except on the bands' nodes (node by node
            # the same bits as one call on all rows: w_intervals treats each node alone).
            w = w.copy()
            w[idx] = w_intervals([rows[k] for k in idx.tolist()])
        self._limits = (rows, w)
        return rows

    def velocity_limits(self, rows: list) -> np.ndarray:
        """The limits :meth:`rows` computed for these rows (not recomputed), else :func:`w_intervals`."""
        if self._limits is not None and self._limits[0] is rows:
            return self._limits[1].copy()
        return w_intervals(rows)

    def rows_at_s(self, s: float, q_seed, sdot_upper_bound: float) -> Rows:
        """The robust rows at any s (w₀ interpolated from the last plane's nodes; band rules by s)."""
        return self.rows_at_many([s], q_seed, sdot_upper_bound)[0]

    def rows_at_many(self, s_values: Sequence[float], q_seed, sdot_upper_bound: float) -> list[Rows]:
        """:meth:`rows_at_s` at several s: the kinematics one after another (warm-started along them),
        then one parametrisation and one batched row computation for all of them."""
        nodes = [self.at(s, 0, q_seed if i == 0 else None) for i, s in enumerate(s_values)]
        names = [name for name, _ in self.uset.joint_damping]
        if self._work is None:
            self._work = self.robot.copy()
        pn = parametric_nodes(self.robot, nodes, names, self._work)
        s_array = np.array([float(s) for s in s_values])
        knots, w0_nodes = self._w0
        w0 = np.interp(s_array, knots, w0_nodes)
        sets = self._member_sets(pn, w0)
        lo, hi = self.limits_at(s_array)
        band_of = [next((i for i, b in enumerate(self.bands) if b.s_range[0] <= s <= b.s_range[1]), None)
                   for s in s_array.tolist()]
        out: list = [None] * len(nodes)
        plain = [k for k, b in enumerate(band_of) if b is None]
        if plain:
            rows = self._rows_for(_subset(sets, plain), pn.J[plain], lo[plain], hi[plain], sdot_upper_bound, w0[plain])
            for j, k in enumerate(plain):
                out[k] = rows[j]
        for k, index in enumerate(band_of):
            if index is None:
                continue
            band, c = self.bands[index], nodes[k]
            n0 = _weak_direction(pn.J[k])[None, :]
            relaxed = _relaxed_sets(_subset(sets, [k]), n0, c.a[None, :], c.c[None, :], c.g[None, :])
            rows = self._rows_for(relaxed, pn.J[[k]], lo[[k]], hi[[k]], sdot_upper_bound, w0[[k]])[0]
            w_lo, w_hi = self.crossing_limits.get(index, (0.0, np.inf))
            out[k] = _with_speed_rows_many([rows], w_lo, [min(w_hi, band.cap(float(s_array[k])))])[0]
        return out

    def _bands(self, pn, w, w_nom) -> list[CrossingBand]:
        """Empty robust stretches around singular positions, widened to where the robust UVC is back
        to its usual ratio to the nominal UVC (and at least ``BAND_WIDENING`` × their width in s)."""
        empty = np.isnan(w[:, 1]) & ~np.isnan(w_nom[:, 1])
        sv = np.linalg.svd(pn.J, compute_uv=False)  # one stacked call: the same values as node by node
        with np.errstate(invalid="ignore", divide="ignore"):
            sigma = np.where(sv[:, 0] > 0, sv[:, -1] / sv[:, 0], 0.0)
            ratio = np.sqrt(w[:, 1] / w_nom[:, 1])
        typical = float(np.nanmedian(ratio)) if np.isfinite(ratio).any() else 1.0
        s_nodes = pn.s
        bands, k, count = [], 0, empty.size
        while k < count:
            if not empty[k]:
                k += 1
                continue
            j = k
            while j + 1 < count and empty[j + 1]:
                j += 1
            inside = slice(k, j + 1)
            if sigma[inside].min() <= BAND_SIGMA_RATIO:
                centre = k + int(np.argmin(sigma[inside]))
                half = 0.5 * (BAND_WIDENING - 1.0) * max(s_nodes[j] - s_nodes[k], 0.0)
                most = 0.5 * (BAND_MAX_WIDENING - 1.0) * max(s_nodes[j] - s_nodes[k], 0.0)
                first, last = k, j
                while first > 0 and s_nodes[first - 1] >= s_nodes[k] - most and (
                        s_nodes[first - 1] >= s_nodes[k] - half or empty[first - 1]
                        or not ratio[first - 1] >= BAND_RATIO * typical):
                    first -= 1
                while last < count - 1 and s_nodes[last + 1] <= s_nodes[j] + most and (
                        s_nodes[last + 1] <= s_nodes[j] + half or empty[last + 1]
                        or not ratio[last + 1] >= BAND_RATIO * typical):
                    last += 1
                bands.append(CrossingBand(float(s_nodes[centre]), first, last,
                                          (float(s_nodes[first]), float(s_nodes[last])),
                                          (float(s_nodes[k]), float(s_nodes[j]))))
            k = j + 1
        # Bands that overlap after widening become one.
        merged: list[CrossingBand] = []
        for b in bands:
            if merged and b.first <= merged[-1].last:
                m = merged[-1]
                m.last = max(m.last, b.last)
                m.s_range = (m.s_range[0], float(s_nodes[m.last]))
                m.empty_range = (m.empty_range[0], b.empty_range[1])
            else:
                merged.append(b)
        return merged


def _tangent_rows(exact: list, w0: np.ndarray) -> list[_SetRows]:
    """Rows per set from :meth:`RobustPathDynamics._exact_rows`: a damped set's linear rows take
    γ ṡ ≤ γ (w + w₀)/(2√w₀) for γ > 0 (the tangent bound at w₀; 0 for γ ≤ 0), and its ``exact``
    rows keep α u + β w + γ √w ≤ q."""
    root = np.sqrt(np.maximum(w0, 0.0))
    per_set = []
    for entry in exact:
        if not isinstance(entry, tuple):
            per_set.append(entry)
            continue
        base, shifted = entry
        r = root[base.fast][:, None]
        gamma = base.q - shifted.q
        up = np.maximum(gamma, 0.0)
        P = base.P.copy()
        P[:, :, 1] += up / (2.0 * r)
        others = {}
        for k, r0 in base.others.items():
            # Where the two structures differ (a rank change between the two computations) γ is
            # taken as 0: no ṡ term.
            r1 = shifted.others[k]
            g_k = r0.q - r1.q if r0.q.shape == r1.q.shape else np.zeros_like(r0.q)
            up_k = np.maximum(g_k, 0.0)
            P_k = r0.P.copy()
            P_k[:, 1] += up_k / (2.0 * root[k])
            others[k] = Rows(P=P_k, q=r0.q - 0.5 * up_k * root[k], singular=r0.singular,
                             sigma_ratio=r0.sigma_ratio, exact=(r0.P, r0.q, g_k))
        per_set.append(_SetRows(base.fast, P, base.q - 0.5 * up * r, base.ratios, others,
                                exact=(base.P, base.q, gamma)))
    return per_set


def _subset(sets, nodes) -> list:
    """The row sets (a, c, g, e, derating) at some of their nodes."""
    return [(a[nodes], c[nodes], g[nodes], None if e is None else e[nodes], d) for a, c, g, e, d in sets]


def _relaxed_sets(sets, n0: np.ndarray, a0: np.ndarray, c0: np.ndarray, g0: np.ndarray) -> list:
    """Row sets with each member's singular-direction force (along n₀, per node) set to the nominal's."""
    def swap(y, y0):
        return y - n0 * np.sum(n0 * (y - y0), axis=1, keepdims=True)

    zero = np.zeros_like(a0)
    return [(swap(a, a0), swap(c, c0), swap(g, g0), None if e is None else swap(e, zero), d) for a, c, g, e, d in sets]


def _with_speed_rows_many(rows_list: Sequence[Rows], w_lo: float, w_hi: Sequence[float]) -> list[Rows]:
    """Each node's rows with the crossing-speed rows w ≤ w_hi[k] and −w ≤ −w_lo appended (γ = 0 for
    them in rows with a √w term): nodes of one row structure in one concatenation."""
    out: list = [None] * len(rows_list)
    groups: dict = {}
    for k, rows in enumerate(rows_list):
        key = (rows.P.shape, None if rows.exact is None else tuple(x.shape for x in rows.exact))
        groups.setdefault(key, []).append(k)
    for (_, exact_shapes), members in groups.items():
        count = len(members)
        extra_P = np.broadcast_to(np.array([[0.0, 1.0], [0.0, -1.0]]), (count, 2, 2))
        extra_q = np.empty((count, 2))
        extra_q[:, 0] = [w_hi[k] for k in members]
        extra_q[:, 1] = -w_lo
        P = np.concatenate([np.array([rows_list[k].P for k in members]), extra_P], axis=1)
        q = np.concatenate([np.array([rows_list[k].q for k in members]), extra_q], axis=1)
        if exact_shapes is not None:
            P_e = np.concatenate([np.array([rows_list[k].exact[0] for k in members]), extra_P], axis=1)
            q_e = np.concatenate([np.array([rows_list[k].exact[1] for k in members]), extra_q], axis=1)
            gamma = np.concatenate([np.array([rows_list[k].exact[2] for k in members]), np.zeros((count, 2))], axis=1)
        for j, k in enumerate(members):
            rows = rows_list[k]
            out[k] = Rows(P=P[j], q=q[j], singular=rows.singular, sigma_ratio=rows.sigma_ratio,
                          exact=None if exact_shapes is None else (P_e[j], q_e[j], gamma[j]))
    return out


def _edge_speeds(band: CrossingBand, s_nodes: np.ndarray, w_robust: np.ndarray, w_relaxed: np.ndarray
                 ) -> tuple[float, float]:
    """ṡ² just outside each end of the band (the robust UVC there; the relaxed one at the path's ends)."""
    out = []
    for k, inside in ((band.first - 1, band.first), (band.last + 1, band.last)):
        value = w_robust[k] if 0 <= k < s_nodes.size else np.nan
        if not np.isfinite(value):
            value = w_relaxed[inside]
        out.append(float(value) if np.isfinite(value) else np.inf)
    return out[0], out[1]


def _weak_direction(J: np.ndarray) -> np.ndarray:
    """The unit task direction in which J's forces are weakest (left singular vector of σ_min)."""
    U, _, _ = np.linalg.svd(J)
    return U[:, -1]


def reserved_robust_dynamics(robot: ClosedChainRobot, path: Path, uset: UncertaintySet, fraction: float,
                             members: Optional[Sequence[Member]] = None,
                             crossing_limits: Optional[dict] = None, cache: Optional[dict] = None) -> RobustPathDynamics:
    """Robust path dynamics with ``fraction`` of each actuator's range in reserve."""
    dynamics = RobustPathDynamics(robot, path, uset, members, cache)
    half = 0.5 * fraction * (dynamics.tau_max - dynamics.tau_min)
    dynamics.tau_min = dynamics.tau_min + half
    dynamics.tau_max = dynamics.tau_max - half
    dynamics.crossing_limits = dict(crossing_limits or {})
    return dynamics
