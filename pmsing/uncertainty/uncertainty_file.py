"""Uncertainty sets: the plants a path must be trackable for (thesis ch. 4.2), read from YAML.

A set is a box of physical parameters; every interval is ``[low, high]`` (a single number is a
zero-width interval)::

    mass_scale: [1.0, 1.15]          # every link's mass and rotational inertia × k (Examples 16, 17)
    bodies:                          # per-body scales, on top of mass_scale (a moving link's name)
      leg1_lower: [0.9, 1.1]
    payload:                         # a point mass rigidly fixed to the task frame
      mass: [0.0, 5.0]               # kg (not scaled by mass_scale)
      com: [[-0.01, 0.01], 0, 0]     # offset from the task frame, in the task frame (m)
    damping:                         # viscous damping, passive and closure joints included
      revolute: [0.0, 3.0]           # N m s/rad, every revolute joint (a point closure counts as one)
      prismatic: [0.0, 6.0]          # N s/m, every prismatic joint
      joints: {leg1_base: [0, 1]}    # per joint, replacing the type's interval for that joint
    derating: [0.9, 1.0]             # fraction of every actuator's force range available

Omitted entries are exact: mass_scale 1, no payload, no damping, derating 1 — the nominal model that
pmsing's verifier uses (it has no damping), so a set of zero-width intervals is that model exactly.

Everything a member's required force depends on is affine in these parameters for fixed path state
(s, s̈, ṡ) — masses, first moments and inertias enter M and b linearly, damping enters as d·ṡ, derating
scales the force box — so a property that must hold for every member of the box and is convex in the
force (the force lies in J·[τ_min, τ_max]) holds for all of them iff it holds at the box's vertices
(:meth:`UncertaintySet.vertices`). The payload's first moment m·c is bilinear in (m, c); its convex
hull is spanned by the vertex products, so the vertices stay exact.
"""

from __future__ import annotations

import dataclasses
import itertools
import os
from typing import Any, Sequence

import numpy as np

from ..files import read_text_bounded
from ..validation import show
from ..yaml_input import load_yaml
from .exceptions import UncertaintyError

#: Largest accepted uncertainty file (bytes).
MAX_UNCERTAINTY_BYTES = 256 * 1024
#: Parameter ranges accepted (a plant outside them is not a plausible machine).
MAX_SCALE = 100.0
MAX_PAYLOAD = 1e4  # kg
MAX_OFFSET = 10.0  # m
MAX_DAMPING = 1e6  # N m s/rad, N s/m
#: Largest number of uncertain parameters (each interval of non-zero width is one).
MAX_PARAMETERS = 64
#: Up to this many parameters every vertex is a member (2^10 = 1024); beyond, a documented corner set.
MAX_FULL_VERTEX_PARAMETERS = 10

TOP_KEYS = ("mass_scale", "bodies", "payload", "damping", "derating")
PAYLOAD_KEYS = ("mass", "com")
DAMPING_KEYS = ("revolute", "prismatic", "joints")


@dataclasses.dataclass(frozen=True)
class Member:
    """One plant of the set: concrete parameter values (the plant samples these; see the simulator)."""

    mass_scale: float = 1.0
    body_scales: tuple[tuple[str, float], ...] = ()
    payload_mass: float = 0.0
    payload_com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    damping_revolute: float = 0.0
    damping_prismatic: float = 0.0
    joint_damping: tuple[tuple[str, float], ...] = ()
    derating: float = 1.0

    def describe(self) -> str:
        parts = [f"mass ×{self.mass_scale:g}"]
        parts += [f"{name} ×{value:g}" for name, value in self.body_scales]
        if self.payload_mass or any(self.payload_com):
            com = ", ".join(f"{v:g}" for v in self.payload_com)
            parts.append(f"payload {self.payload_mass:g} kg at ({com}) m")
        parts.append(f"damping {self.damping_revolute:g} N·m·s/rad, {self.damping_prismatic:g} N·s/m")
        parts += [f"{name} damping {value:g}" for name, value in self.joint_damping]
        if self.derating != 1.0:
            parts.append(f"derating {self.derating:g}")
        return ", ".join(parts)

    def as_dict(self) -> dict:
        return {"mass_scale": self.mass_scale, "body_scales": dict(self.body_scales),
                "payload_mass": self.payload_mass, "payload_com": list(self.payload_com),
                "damping_revolute": self.damping_revolute, "damping_prismatic": self.damping_prismatic,
                "joint_damping": dict(self.joint_damping), "derating": self.derating}

    @property
    def has_damping(self) -> bool:
        return bool(self.damping_revolute or self.damping_prismatic or any(v for _, v in self.joint_damping))

    def __repr__(self) -> str:
        return f"Member({self.describe()})"


Interval = tuple[float, float]


@dataclasses.dataclass(frozen=True)
class UncertaintySet:
    """A box of plant parameters (see the module docstring); every field is an interval."""

    mass_scale: Interval = (1.0, 1.0)
    body_scales: tuple[tuple[str, Interval], ...] = ()
    payload_mass: Interval = (0.0, 0.0)
    payload_com: tuple[Interval, Interval, Interval] = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
    damping_revolute: Interval = (0.0, 0.0)
    damping_prismatic: Interval = (0.0, 0.0)
    joint_damping: tuple[tuple[str, Interval], ...] = ()
    derating: Interval = (1.0, 1.0)
    name: str = "uncertainty"

    # The parameters as (key, interval) in a fixed order; a member is built from one value per key.
    def _parameters(self) -> list[tuple[tuple, Interval]]:
        out: list[tuple[tuple, Interval]] = [(("mass_scale",), self.mass_scale)]
        out += [(("body", name), iv) for name, iv in self.body_scales]
        out += [(("payload_mass",), self.payload_mass)]
        out += [(("payload_com", k), iv) for k, iv in enumerate(self.payload_com)]
        out += [(("damping_revolute",), self.damping_revolute), (("damping_prismatic",), self.damping_prismatic)]
        out += [(("joint", name), iv) for name, iv in self.joint_damping]
        out += [(("derating",), self.derating)]
        return out

    @property
    def uncertain(self) -> int:
        """How many parameters have an interval of non-zero width."""
        return sum(1 for _, (lo, hi) in self._parameters() if hi > lo)

    @property
    def is_nominal(self) -> bool:
        """Whether the set is the verifier's nominal model exactly (one member, all defaults)."""
        return self.uncertain == 0 and self.member_at(lambda key, iv: iv[0]) == Member()

    def member_at(self, pick) -> Member:
        """The member with value ``pick(key, interval)`` for every parameter."""
        values = {key: float(pick(key, iv)) for key, iv in self._parameters()}
        return Member(
            mass_scale=values[("mass_scale",)],
            body_scales=tuple((name, values[("body", name)]) for name, _ in self.body_scales),
            payload_mass=values[("payload_mass",)],
            payload_com=tuple(values[("payload_com", k)] for k in range(3)),  # type: ignore[arg-type]
            damping_revolute=values[("damping_revolute",)], damping_prismatic=values[("damping_prismatic",)],
            joint_damping=tuple((name, values[("joint", name)]) for name, _ in self.joint_damping),
            derating=values[("derating",)],
        )

    def vertices(self) -> list[Member]:
        """Every vertex of the box (2^p for p uncertain parameters, p ≤ MAX_FULL_VERTEX_PARAMETERS).

        Beyond that, a corner set of 2p + 2: all-low, all-high, and each parameter alone at its other
        end from each of those two (documented in docs/robustness.md: exact for separable worst cases,
        e.g. a global scale with independent damping; not a proof for arbitrary interactions).
        """
        params = self._parameters()
        uncertain = [key for key, (lo, hi) in params if hi > lo]
        if len(uncertain) <= MAX_FULL_VERTEX_PARAMETERS:
            members = []
            for corner in itertools.product((0, 1), repeat=len(uncertain)):
                choice = dict(zip(uncertain, corner))
                members.append(self.member_at(lambda key, iv, c=choice: iv[c.get(key, 0)]))
            return members
        members = [self.member_at(lambda key, iv: iv[0]), self.member_at(lambda key, iv: iv[1])]
        for base in (0, 1):
            for flipped in uncertain:
                members.append(self.member_at(
                    lambda key, iv, b=base, f=flipped: iv[1 - b] if key == f else iv[b]))
        return members

    def random_members(self, count: int, seed: int = 0) -> list[Member]:
        """``count`` members drawn uniformly from the box (numpy's default generator, ``seed``)."""
        rng = np.random.default_rng(seed)
        params = self._parameters()
        out = []
        for _ in range(int(count)):
            draws = {key: (lo if hi == lo else float(rng.uniform(lo, hi))) for key, (lo, hi) in params}
            out.append(self.member_at(lambda key, iv, d=draws: d[key]))
        return out

    def scaled(self, parameter: str, value: float) -> "UncertaintySet":
        """A copy with ``payload`` (mass interval [lo, value]) or ``mass-scale`` ([lo, value]) widened."""
        if parameter == "payload":
            return dataclasses.replace(self, payload_mass=(self.payload_mass[0], float(value)))
        if parameter == "mass-scale":
            return dataclasses.replace(self, mass_scale=(self.mass_scale[0], float(value)))
        raise UncertaintyError(f"unknown parameter {parameter!r}: payload or mass-scale")

    def widened(self, factor: float) -> "UncertaintySet":
        """A copy whose intervals of non-zero width are ``factor`` times as wide about their centres,
        clipped to the ranges a file accepts (masses and derating above 0, damping and payload at least
        0, derating at most 1). It contains this set: every member of this set is a member of it."""
        def wider(iv: Interval, low: float, high: float) -> Interval:
            lo, hi = iv
            if not hi > lo:
                return iv
            centre, half = 0.5 * (lo + hi), 0.5 * factor * (hi - lo)
            return (min(lo, max(low, centre - half)), max(hi, min(high, centre + half)))

        return dataclasses.replace(
            self, mass_scale=wider(self.mass_scale, 1e-3, MAX_SCALE),
            body_scales=tuple((n, wider(iv, 0.0, MAX_SCALE)) for n, iv in self.body_scales),
            payload_mass=wider(self.payload_mass, 0.0, MAX_PAYLOAD),
            payload_com=tuple(wider(iv, -MAX_OFFSET, MAX_OFFSET) for iv in self.payload_com),  # type: ignore[arg-type]
            damping_revolute=wider(self.damping_revolute, 0.0, MAX_DAMPING),
            damping_prismatic=wider(self.damping_prismatic, 0.0, MAX_DAMPING),
            joint_damping=tuple((n, wider(iv, 0.0, MAX_DAMPING)) for n, iv in self.joint_damping),
            derating=wider(self.derating, 1e-3, 1.0), name=f"{self.name} widened ×{factor:g}")

    def describe(self) -> str:
        parts = []
        for key, (lo, hi) in self._parameters():
            default = {"mass_scale": 1.0, "derating": 1.0}.get(key[0], 0.0 if key[0] != "body" else 1.0)
            if lo == hi == default:
                continue
            label = ".".join(str(k) for k in key)
            parts.append(f"{label} [{lo:g}, {hi:g}]")
        return "; ".join(parts) if parts else "nominal (no uncertainty)"

    def as_dict(self) -> dict:
        return {"name": self.name, "description": self.describe(), "uncertain_parameters": self.uncertain}

    def __repr__(self) -> str:
        return f"UncertaintySet({self.describe()})"


def _interval(value: Any, what: str, low: float, high: float) -> Interval:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value, value]
    if (not isinstance(value, list) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise UncertaintyError(f"{what} must be a number or an interval [low, high]")
    lo, hi = float(value[0]), float(value[1])
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise UncertaintyError(f"{what} [{show(value[0])}, {show(value[1])}] must be finite")
    if lo > hi:
        raise UncertaintyError(f"{what} [{show(lo)}, {show(hi)}]: low is above high")
    if lo < low or hi > high:
        raise UncertaintyError(f"{what} [{show(lo)}, {show(hi)}] must lie in [{show(low)}, {show(high)}]")
    return lo, hi


def _named(value: Any, what: str, low: float, high: float) -> tuple[tuple[str, Interval], ...]:
    if value is None:
        return ()
    if not isinstance(value, dict):
        raise UncertaintyError(f"{what} must be a mapping from names to intervals")
    out = []
    for name, iv in value.items():
        if not isinstance(name, str) or not name or len(name) > 200:
            raise UncertaintyError(f"{what}: names must be non-empty strings")
        out.append((name, _interval(iv, f"{what}.{name}", low, high)))
    return tuple(out)


def _check_keys(document: dict, keys: Sequence[str], where: str) -> None:
    unknown = sorted(str(k) for k in set(document) - set(keys))
    if unknown:
        raise UncertaintyError(f"{where}: unknown key {unknown[0]!r} (accepted: {', '.join(keys)})")


def parse_uncertainty(document: Any, where: str = "uncertainty") -> UncertaintySet:
    """Validate plain data (a parsed YAML mapping) into an :class:`UncertaintySet`."""
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise UncertaintyError(f"{where}: an uncertainty set is a mapping (mass_scale, bodies, payload, "
                               "damping, derating)")
    _check_keys(document, TOP_KEYS, where)
    try:
        mass_scale = _interval(document.get("mass_scale", 1.0), "mass_scale", 1e-3, MAX_SCALE)
        bodies = _named(document.get("bodies"), "bodies", 0.0, MAX_SCALE)
        payload = document.get("payload") or {}
        if not isinstance(payload, dict):
            raise UncertaintyError("payload must be a mapping with mass and com")
        _check_keys(payload, PAYLOAD_KEYS, f"{where}: payload")
        payload_mass = _interval(payload.get("mass", 0.0), "payload.mass", 0.0, MAX_PAYLOAD)
        com = payload.get("com", [0.0, 0.0, 0.0])
        if not isinstance(com, list) or len(com) != 3:
            raise UncertaintyError("payload.com must list three offsets (x, y, z), each a number or an interval")
        payload_com = tuple(_interval(v, f"payload.com[{k}]", -MAX_OFFSET, MAX_OFFSET) for k, v in enumerate(com))
        damping = document.get("damping") or {}
        if not isinstance(damping, dict):
            raise UncertaintyError("damping must be a mapping with revolute, prismatic and joints")
        _check_keys(damping, DAMPING_KEYS, f"{where}: damping")
        revolute = _interval(damping.get("revolute", 0.0), "damping.revolute", 0.0, MAX_DAMPING)
        prismatic = _interval(damping.get("prismatic", 0.0), "damping.prismatic", 0.0, MAX_DAMPING)
        joints = _named(damping.get("joints"), "damping.joints", 0.0, MAX_DAMPING)
        derating = _interval(document.get("derating", 1.0), "derating", 1e-3, 1.0)
    except UncertaintyError as exc:
        message = str(exc)
        raise UncertaintyError(message if message.startswith(where) else f"{where}: {message}") from None
    result = UncertaintySet(mass_scale, bodies, payload_mass, payload_com, revolute, prismatic,  # type: ignore[arg-type]
                            joints, derating, name=os.path.basename(where))
    if result.uncertain > MAX_PARAMETERS:
        raise UncertaintyError(f"{where}: {result.uncertain} uncertain parameters; at most {MAX_PARAMETERS}")
    return result


def load_uncertainty(filename: str | os.PathLike[str]) -> UncertaintySet:
    """Read an uncertainty file (strict YAML, bounded size; see the module docstring)."""
    return load_uncertainty_with_digest(filename)[0]


def load_uncertainty_with_digest(filename: str | os.PathLike[str]) -> tuple[UncertaintySet, str]:
    """:func:`load_uncertainty` and the SHA-256 (hex) of the very bytes parsed — one read, so the
    digest a study keys its results by is that of the set it computes with."""
    import hashlib

    where = os.fspath(filename)
    text = read_text_bounded(where, MAX_UNCERTAINTY_BYTES, "uncertainty file", UncertaintyError, UncertaintyError)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return parse_uncertainty(load_yaml(text, where, UncertaintyError), where), digest


def check_names(uset: UncertaintySet, robot) -> None:
    """Refuse body or joint names the robot does not have (a typo would silently mean 'exact')."""
    from ..model.exceptions import UnknownFrameError

    for name, _ in uset.body_scales:
        try:
            robot.body_joint(name)
        except UnknownFrameError as exc:
            raise UncertaintyError(f"bodies: {exc}") from None
    joints = set(robot.model.names[1:]) | {c.name for c in robot.closures}
    for name, _ in uset.joint_damping:
        if name not in joints:
            raise UncertaintyError(f"{uset.name}: damping.joints: {robot.name} has no joint {name!r}")


def combine(members: Sequence[Member]) -> list[Member]:
    """Members without repeats, in order."""
    seen, out = set(), []
    for m in members:
        if m not in seen:
            seen.add(m)
            out.append(m)
    return out


__all__ = ["Member", "UncertaintySet", "load_uncertainty", "parse_uncertainty", "check_names", "combine",
           ]
