"""Study files: a family of verifications or plans as data (YAML), expanded into cases.

```yaml
name: leg_pair_crossings
robot: ../robots/planar_2rpr.urdf      # relative to this file (any ROBOT pmsing loads; task/actuators for MJCF...)
                                       # or {generator: stewart, base_radius: {linspace: [0.4, 0.6, 5]}, ...}:
                                       # a design axis per parameter (pmsing.model.generators.stewart)
compute: verify                        # verify | plan (plan: the time-optimal trajectory and its duration)
                                       # | robust (robust verdict and plan for an uncertainty set)
                                       # | simulate (plan, then track it on plants drawn from a set)
grid_points: 300
margin: 0.0                            # plan only: the force margin
paths:
  family: line                         # straight segments through a point at an angle
  point_x: {linspace: [0.40, 0.60, 40]}
  point_y: 0.0
  angle_deg: {linspace: [20, 160, 50]}
  length: 0.2
```

``compute: robust`` needs ``uncertainty: SET.yaml`` (relative to the study, confined to its folder;
docs/robustness.md) and takes ``tolerance`` (m, default 0.002), ``control_rate`` (Hz, default 1000: the
rig's control rate, which the deviations are predicted for and the members are simulated at) and
``payloads: [kg, ...]`` (an axis: each case's payload-mass interval is [set's low, value]).

``compute: simulate`` answers "how often does tracking succeed over plants drawn from the set?": per
path (and payload) it plans a trajectory — ``trajectory: robust`` (default: the robust plan for the set
within ``tolerance``) or ``time-optimal`` (the nominal plan with ``margin``) — and simulates
``controller`` (``modified``, default, or ``conventional``) on the full plant of every member
``members`` names: ``vertices`` (default), a count N of random members (drawn with ``seed``), or
``vertices+N``. Each (path, payload, member) is a case: its row has the member, whether the end was
reached, the maximum deviation, the saturated fraction, and ``trackable`` = tracked (end reached
within the tolerance). It needs ``uncertainty`` and takes ``tolerance``, ``control_rate`` and ``payloads``
as above.

A parameter is a number, a list of numbers, ``{linspace: [start, stop, count]}`` or
``{random: [low, high]}`` (drawn with ``seed``, ``samples`` draws of every random parameter together).
The cases are the product of the list-valued parameters. Families:

* ``line`` — r(s) = p + (s − L/2) u(angle), s ∈ [0, L]: point (``point_x``, ``point_y``), ``angle_deg``
  from the x axis, ``length`` L (m); for the leg pair, lines through y = 0 cross its singular line;
* ``arc`` — the circular arc of signed ``curvature`` κ (1/m; positive turns left, 0 is the line) whose
  midpoint is the point and whose tangent there is at ``angle_deg``: r(s) = p + (sin θ(s) − sin θ₀,
  cos θ₀ − cos θ(s))/κ with θ(s) = θ₀ + κ (s − L/2), s ∈ [0, L]; |κ| L ≤ 2π;
* ``file`` — ``files: [a.yaml, thesis:2, ...]`` (path files relative to the study, or built-ins);
* ``spline`` — ``count`` random cubic splines through ``waypoints`` points drawn uniformly in the box
  ``low``–``high`` (task coordinates); spline k's points come from numpy's generator seeded with
  [``seed``, k], so any case can be rebuilt alone (:func:`spline_path`).

Bounded like every input: at most MAX_CASES cases, strict YAML, names and files confined to the study's
folder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
from typing import Any, Optional

import numpy as np

from ..exceptions import InputError
from ..files import read_text_bounded
from ..yaml_input import load_yaml

#: Largest study (cases) and study file (bytes) accepted.
MAX_CASES = 1_000_000
MAX_STUDY_BYTES = 1 << 18
COMPUTE = ("verify", "plan", "robust", "simulate")
#: What a simulate study tracks, and with which controller.
TRAJECTORIES = ("robust", "time-optimal")
CONTROLLERS = ("modified", "conventional")
FAMILIES = ("line", "arc", "file", "spline")
#: An arc turns by at most one full circle (|curvature| × length, rad).
MAX_ARC_TURN = 2.0 * math.pi
#: Random splines: at most this many waypoints each.
MAX_SPLINE_WAYPOINTS = 32
STUDY_KEYS = ("name", "robot", "task", "actuators", "compute", "grid_points", "margin", "paths", "seed", "samples",
              "uncertainty", "tolerance", "payloads", "members", "trajectory", "controller", "control_rate")
#: Most payload values one robust study sweeps.
MAX_PAYLOADS = 1000
#: A robust or simulate study's control rate when it names none (Hz): the simulator's CONTROL_RATE,
#: written out so that reading a study does not import the simulation (tests/test_robust.py compares them).
DEFAULT_CONTROL_RATE = 1000.0


class StudyError(InputError):
    """A study file that cannot be run as written."""


@dataclasses.dataclass(frozen=True)
class Study:
    """An expanded study: what to compute and the cases (one mapping of inputs each)."""

    name: str
    robot: str
    robot_digest: str
    task: Optional[str]
    actuators: tuple[str, ...]
    compute: str
    grid_points: int
    margin: float
    family: str
    cases: tuple[dict, ...]
    folder: str
    uncertainty: Optional[str] = None  # robust: the uncertainty file (absolute, inside the folder)
    design_parameters: tuple = ()  # generator studies: the case keys that are design parameters
    uncertainty_digest: str = ""
    tolerance: float = 2e-3
    members: str = "vertices"  # simulate: which members of the set (see choose_members)
    seed: int = 0  # simulate: the random members' seed
    trajectory: str = "robust"  # simulate: what is tracked
    controller: str = "modified"  # simulate
    control_rate: float = DEFAULT_CONTROL_RATE  # robust, simulate: Hz

    def __repr__(self) -> str:
        return f"Study({self.name!r}, {len(self.cases)} {self.compute} cases of {self.family} paths on {self.robot!r})"

    def case_id(self, case: dict) -> str:
        """Content address of a case: its inputs, what is computed and how, the robot file's bytes and
        pmsing's version — a rerun recomputes a case only when one of them changed."""
        from .. import __version__

        key = {"case": case, "compute": self.compute, "grid_points": self.grid_points, "margin": self.margin,
               "robot": self.robot_digest, "task": self.task, "actuators": list(self.actuators),
               "family": self.family, "version": __version__}
        if self.compute in ("robust", "simulate"):
            key |= {"uncertainty": self.uncertainty_digest, "tolerance": self.tolerance}
            if self.control_rate != DEFAULT_CONTROL_RATE:  # (so the case ids of studies written before it stay)
                key |= {"control_rate": self.control_rate}
        if self.compute == "simulate":
            key |= {"members": self.members, "seed": self.seed, "trajectory": self.trajectory,
                    "controller": self.controller}
        return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:24]


def _values(value: Any, name: str, rng: np.random.Generator, samples: int) -> list:
    if isinstance(value, bool):
        raise StudyError(f"{name}: expected numbers, got a boolean")
    if isinstance(value, (int, float)):
        return [float(value)]
    if isinstance(value, str):
        return [value]
    if isinstance(value, list):
        if not value or len(value) > MAX_CASES or not all(isinstance(v, (int, float, str)) and not isinstance(v, bool)
                                                          for v in value):
            raise StudyError(f"{name}: a list must hold numbers or names")
        return [float(v) if not isinstance(v, str) else v for v in value]
    if isinstance(value, dict) and set(value) == {"linspace"}:
        spec = value["linspace"]
        if not (isinstance(spec, list) and len(spec) == 3 and all(isinstance(v, (int, float)) for v in spec)):
            raise StudyError(f"{name}: linspace takes [start, stop, count]")
        count = int(spec[2])
        if count != spec[2] or not 1 <= count <= MAX_CASES:
            raise StudyError(f"{name}: the linspace count must be a whole number in [1, {MAX_CASES}]")
        return np.linspace(float(spec[0]), float(spec[1]), count).tolist()
    if isinstance(value, dict) and set(value) == {"random"}:
        spec = value["random"]
        if not (isinstance(spec, list) and len(spec) == 2 and all(isinstance(v, (int, float)) for v in spec)
                and all(math.isfinite(v) for v in spec) and spec[0] <= spec[1]):
            raise StudyError(f"{name}: random takes [low, high], finite numbers with low ≤ high")
        return {"random": rng.uniform(float(spec[0]), float(spec[1]), samples).tolist()}  # type: ignore[return-value]
    raise StudyError(f"{name}: expected a number, a list, {{linspace: [a, b, n]}} or {{random: [low, high]}}")


def _finite(values: list, name: str) -> None:
    if any(isinstance(v, float) and not math.isfinite(v) for v in values):
        raise StudyError(f"{name}: contains a non-finite number")


def load_study(filename: str | os.PathLike[str]) -> Study:
    """Read and expand a study file (see the module docstring)."""
    where = os.fspath(filename)
    document = load_yaml(read_text_bounded(where, MAX_STUDY_BYTES, "study file", StudyError, StudyError), where,
                         StudyError)
    if not isinstance(document, dict):
        raise StudyError(f"{where}: a study is a mapping with robot, compute and paths")
    unknown = sorted(set(document) - set(STUDY_KEYS))
    if unknown:
        raise StudyError(f"{where}: unknown key {unknown[0]!r} (accepted: {', '.join(STUDY_KEYS)})")
    folder = os.path.dirname(os.path.abspath(where))
    robot = document.get("robot")
    generator, design_axes = None, {}
    if isinstance(robot, dict):
        generator = robot.get("generator")
        from ..model.generators import GENERATORS
        from ..model.generators.stewart import StewartDesign

        if generator not in GENERATORS:
            raise StudyError(f"{where}: robot.generator must be one of {', '.join(GENERATORS)}")
        for name, value in robot.items():
            if name == "generator":
                continue
            if name not in StewartDesign.RANGES:
                raise StudyError(f"{where}: robot: unknown {generator} design parameter {name!r} "
                                 f"(accepted: {', '.join(StewartDesign.RANGES)})")
            design_axes[name] = value
        robot = f"generator:{generator}"
    if not isinstance(robot, str) or not robot:
        raise StudyError(f"{where}: robot must name a robot file or be {{generator: NAME, parameters...}}")
    robot_path = robot if robot.startswith(("example-robot-data:", "generator:")) else os.path.normpath(os.path.join(folder, robot))
    digest = "example-robot-data" if generator is None else f"{robot} (pmsing's own code: the version covers it)"
    if not robot.startswith(("example-robot-data:", "generator:")):
        try:
            with open(robot_path, "rb") as stream:
                digest = hashlib.sha256(stream.read(1 << 24)).hexdigest()
        except OSError as exc:
            raise StudyError(f"{where}: robot {robot!r}: {exc.strerror}") from None
    compute = document.get("compute", "verify")
    if compute not in COMPUTE:
        raise StudyError(f"{where}: compute {compute!r} is not one of {', '.join(COMPUTE)}")
    grid = document.get("grid_points", 300)
    if not isinstance(grid, int) or isinstance(grid, bool) or not 10 <= grid <= 100_000:
        raise StudyError(f"{where}: grid_points must be a whole number in [10, 100000]")
    margin = document.get("margin", 0.0)
    if not isinstance(margin, (int, float)) or isinstance(margin, bool) or not 0.0 <= margin < 1.0:
        raise StudyError(f"{where}: margin must be a number in [0, 1)")
    seed = document.get("seed", 0)
    samples = document.get("samples", 100)
    if not (isinstance(seed, int) and isinstance(samples, int)) or not 1 <= samples <= MAX_CASES:
        raise StudyError(f"{where}: seed and samples must be whole numbers (samples in [1, {MAX_CASES}])")
    paths = document.get("paths")
    if not isinstance(paths, dict) or paths.get("family") not in FAMILIES:
        raise StudyError(f"{where}: paths must be a mapping with family: {' | '.join(FAMILIES)}")
    family = paths["family"]
    rng = np.random.default_rng(seed)
    if family in ("line", "arc"):
        names = ("point_x", "point_y", "angle_deg", "length") + (("curvature",) if family == "arc" else ())
        extra = sorted(set(paths) - {"family", *names})
        if extra:
            raise StudyError(f"{where}: {family} paths take {', '.join(names)}, not {extra[0]!r}")
        grids, randoms = {}, {}
        for name in names:
            if name not in paths:
                raise StudyError(f"{where}: {family} paths need {name}")
            values = _values(paths[name], f"{where} paths.{name}", rng, samples)
            if isinstance(values, dict):
                randoms[name] = values["random"]
                _finite(randoms[name], f"{where} paths.{name}")
            else:
                _finite(values, f"{where} paths.{name}")
                grids[name] = values
        if any(isinstance(v, str) for values in grids.values() for v in values):
            raise StudyError(f"{where}: {family} parameters must be numbers")
        grid_names = [n for n in names if n in grids]
        count = math.prod(len(grids[n]) for n in grid_names) * (samples if randoms else 1)
        if count > MAX_CASES:
            raise StudyError(f"{where}: {count} cases exceed the limit of {MAX_CASES}")
        cases = []
        for combo in itertools.product(*(grids[n] for n in grid_names)):
            base = dict(zip(grid_names, combo))
            if randoms:
                for k in range(samples):
                    cases.append(base | {n: randoms[n][k] for n in randoms})
            else:
                cases.append(base)
        for case in cases:
            if not case["length"] > 0:
                raise StudyError(f"{where}: {family} length must be positive")
            if family == "arc" and not abs(case["curvature"]) * case["length"] <= MAX_ARC_TURN:
                raise StudyError(f"{where}: an arc turns by |curvature| × length = "
                                 f"{abs(case['curvature']) * case['length']:.4g} rad; at most 2π (one full turn)")
    elif family == "spline":
        names = ("count", "waypoints", "low", "high")
        extra = sorted(set(paths) - {"family", *names})
        if extra:
            raise StudyError(f"{where}: spline paths take {', '.join(names)}, not {extra[0]!r}")
        count, waypoints = paths.get("count"), paths.get("waypoints", 4)
        low, high = paths.get("low"), paths.get("high")
        if not (isinstance(count, int) and not isinstance(count, bool) and 1 <= count <= MAX_CASES):
            raise StudyError(f"{where}: spline count must be a whole number in [1, {MAX_CASES}]")
        if not (isinstance(waypoints, int) and not isinstance(waypoints, bool) and 2 <= waypoints <= MAX_SPLINE_WAYPOINTS):
            raise StudyError(f"{where}: spline waypoints must be a whole number in [2, {MAX_SPLINE_WAYPOINTS}]")
        box_ok = (isinstance(low, list) and isinstance(high, list) and 1 <= len(low) == len(high) <= 6
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                          for v in low + high) and all(a < b for a, b in zip(low, high)))
        if not box_ok:
            raise StudyError(f"{where}: spline low and high must be equally long lists of finite numbers, low < high")
        cases = [{"spline": k, "spline_seed": int(seed), "waypoints": waypoints,
                  "low": [float(v) for v in low], "high": [float(v) for v in high]} for k in range(count)]
    else:
        files = paths.get("files")
        if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
            raise StudyError(f"{where}: file paths need files: [a list of path files or thesis:N]")
        cases = []
        for name in files:
            if name.startswith("thesis:"):
                cases.append({"path": name})
                continue
            resolved = os.path.realpath(os.path.join(folder, name))
            if os.path.commonpath([resolved, os.path.realpath(folder)]) != os.path.realpath(folder):
                raise StudyError(f"{where}: path file {name!r} is outside the study's folder")
            # Relative to the study's folder (rows and content addresses do not depend on where the
            # folder is), with the file's digest, so that editing the file recomputes its cases.
            cases.append({"path": os.path.relpath(resolved, os.path.realpath(folder)).replace(os.sep, "/"),
                          "path_digest": _file_digest(resolved, where, name)})
    if design_axes:
        from ..model.generators.stewart import StewartDesign

        grids, randoms = {}, {}
        for name, value in design_axes.items():
            values = _values(value, f"{where} robot.{name}", rng, samples)
            if isinstance(values, dict):
                randoms[name] = values["random"]
            else:
                grids[name] = values
        designs = [dict(zip(grids, combo)) for combo in itertools.product(*grids.values())]
        if randoms:
            designs = [d | {n: randoms[n][k] for n in randoms} for d in designs for k in range(samples)]
        for design in designs:
            try:
                StewartDesign.from_parameters(design)
            except ValueError as exc:
                raise StudyError(f"{where}: robot: {exc}") from None
        if len(designs) * len(cases) > MAX_CASES:
            raise StudyError(f"{where}: {len(designs) * len(cases)} cases exceed the limit of {MAX_CASES}")
        cases = [design | case for design in designs for case in cases]
    uncertainty, uncertainty_digest, tolerance, control_rate = None, "", 2e-3, DEFAULT_CONTROL_RATE
    members, trajectory, controller = "vertices", "robust", "modified"
    if compute in ("robust", "simulate"):
        name = document.get("uncertainty")
        if not isinstance(name, str) or not name:
            raise StudyError(f"{where}: compute {compute} needs uncertainty: an uncertainty file")
        uncertainty = os.path.realpath(os.path.join(folder, name))
        if os.path.commonpath([uncertainty, os.path.realpath(folder)]) != os.path.realpath(folder):
            raise StudyError(f"{where}: uncertainty file {name!r} is outside the study's folder")
        from ..uncertainty.exceptions import UncertaintyError
        from ..uncertainty.uncertainty_file import load_uncertainty_with_digest

        try:  # (read once: the digest is that of the set parsed)
            base_set, uncertainty_digest = load_uncertainty_with_digest(uncertainty)
        except UncertaintyError as exc:
            raise StudyError(f"{where}: uncertainty {name!r}: {exc}") from None
        tolerance = document.get("tolerance", 2e-3)
        if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not 0 < tolerance <= 1:
            raise StudyError(f"{where}: tolerance must be a length in (0, 1] m")
        from ..simulation.closed_loop import MAX_CONTROL_RATE, MIN_CONTROL_RATE

        control_rate = document.get("control_rate", DEFAULT_CONTROL_RATE)
        if (isinstance(control_rate, bool) or not isinstance(control_rate, (int, float))
                or not MIN_CONTROL_RATE <= control_rate <= MAX_CONTROL_RATE):
            raise StudyError(f"{where}: control_rate must be a rate in [{MIN_CONTROL_RATE:g}, {MAX_CONTROL_RATE:g}] Hz")
        payloads = document.get("payloads")
        if payloads is not None:
            values = _values(payloads, f"{where} payloads", rng, samples)
            if (isinstance(values, dict) or not values or len(values) > MAX_PAYLOADS
                    or any(isinstance(v, (bool, str)) or not 0 <= v <= 1e4 for v in values)):
                raise StudyError(f"{where}: payloads must list at most {MAX_PAYLOADS} masses in [0, 10000] kg")
            cases = [case | {"payload": float(m)} for case in cases for m in values]
            if len(cases) > MAX_CASES:
                raise StudyError(f"{where}: {len(cases)} cases exceed the limit of {MAX_CASES}")
    elif any(k in document for k in ("uncertainty", "tolerance", "payloads", "control_rate")):
        raise StudyError(f"{where}: uncertainty, tolerance, control_rate and payloads need compute: robust or simulate")
    if compute == "simulate":
        members, trajectory, controller = (document.get(k, default) for k, default in
                                           (("members", "vertices"), ("trajectory", "robust"),
                                            ("controller", "modified")))
        if isinstance(members, int) and not isinstance(members, bool):
            members = str(members)
        if trajectory not in TRAJECTORIES or controller not in CONTROLLERS or not isinstance(members, str):
            raise StudyError(f"{where}: simulate takes trajectory: {' | '.join(TRAJECTORIES)}, controller: "
                             f"{' | '.join(CONTROLLERS)} and members: vertices | N | vertices+N")
        cases = _member_cases(cases, base_set, members, seed, where)
    elif any(k in document for k in ("members", "trajectory", "controller")):
        raise StudyError(f"{where}: members, trajectory and controller need compute: simulate")
    task = document.get("task")
    actuators = document.get("actuators", [])
    if task is not None and not isinstance(task, str) or not isinstance(actuators, list):
        raise StudyError(f"{where}: task must be FRAME[:AXES] and actuators a list of NAME=MIN:MAX")
    return Study(name=str(document.get("name", os.path.splitext(os.path.basename(where))[0])), robot=robot_path,
                 robot_digest=digest, task=task, actuators=tuple(str(a) for a in actuators), compute=compute,
                 grid_points=grid, margin=float(margin), family=family, cases=tuple(cases), folder=folder,
                 uncertainty=uncertainty, uncertainty_digest=uncertainty_digest, tolerance=float(tolerance),
                 design_parameters=tuple(design_axes), members=members, seed=int(seed), trajectory=trajectory,
                 controller=controller, control_rate=float(control_rate))


def case_set(uset, case: dict):
    """A robust or simulate case's uncertainty set: the study's, its payload interval widened to
    [low, the case's payload] when the study sweeps payloads."""
    if "payload" not in case:
        return uset
    return uset.scaled("payload", max(case["payload"], uset.payload_mass[0]))


def _member_cases(cases: list, base, members: str, seed: int, where: str) -> list:
    """Each case once per member of its set (``base``, the study's; the members' count can differ
    between payloads: a zero-width payload interval has half the vertices)."""
    from ..uncertainty.exceptions import UncertaintyError
    from ..uncertainty.member_runs import choose_members

    try:
        counts: dict = {}
        out = []
        for case in cases:
            payload = case.get("payload")
            if payload not in counts:
                counts[payload] = len(choose_members(case_set(base, case), members, seed))
            out += [case | {"member": k} for k in range(counts[payload])]
    except UncertaintyError as exc:
        raise StudyError(f"{where}: {exc}") from None
    if len(out) > MAX_CASES:
        raise StudyError(f"{where}: {len(out)} cases exceed the limit of {MAX_CASES}")
    return out


def spline_path(case: dict, name: str):
    """The random spline of a ``spline`` case: its waypoints from numpy's generator seeded [seed, k]."""
    from ..path import SplinePath

    rng = np.random.default_rng([int(case["spline_seed"]), int(case["spline"])])
    points = rng.uniform(case["low"], case["high"], size=(int(case["waypoints"]), len(case["low"])))
    return SplinePath(points, name=name)


def _file_digest(resolved: str, where: str, name: str) -> str:
    """sha256 of a path file's bytes (read up to the path reader's size bound; it refuses larger)."""
    from ..path.path_file import MAX_PATH_FILE_SIZE

    try:
        with open(resolved, "rb") as stream:
            return hashlib.sha256(stream.read(MAX_PATH_FILE_SIZE + 1)).hexdigest()
    except OSError as exc:
        raise StudyError(f"{where}: cannot read path file {name!r} ({exc.strerror or exc})") from None


def case_path(study: "Study", case: dict, name: str):
    """The path of any case of ``study`` (a file family's files relative to the study's folder)."""
    from ..path import load_path

    if study.family == "line":
        return line_path(case, name)
    if study.family == "arc":
        return arc_path(case, name)
    if study.family == "spline":
        return spline_path(case, name)
    spec = case["path"]
    if spec.startswith("thesis:"):
        return load_path(spec)
    return load_path(os.path.join(study.folder, spec))


def line_path(case: dict, name: str):
    """The straight path of a ``line`` case (an expression path: exact derivatives, pmsing's checks)."""
    from ..path import path_from_document

    x0, y0, length = float(case["point_x"]), float(case["point_y"]), float(case["length"])  # plain floats: exact reprs
    angle = math.radians(float(case["angle_deg"]))
    half = length / 2
    ux, uy = math.cos(angle), math.sin(angle)
    doc = {"type": "expressions", "pieces": [{"s": [0.0, length], "x": [
        f"{x0!r} + ({ux!r})*(s - {half!r})", f"{y0!r} + ({uy!r})*(s - {half!r})"]}]}
    return path_from_document(doc, name)


def arc_path(case: dict, name: str):
    """The circular arc of an ``arc`` case (an expression path: exact derivatives); curvature 0 is the
    line through the point. Arc length is the parameter: |r′| = 1, the tangent at s = L/2 is at
    ``angle_deg`` and r(L/2) is the point."""
    from ..path import path_from_document

    kappa = float(case["curvature"])
    if kappa == 0.0:
        return line_path(case, name)
    x0, y0, length = float(case["point_x"]), float(case["point_y"]), float(case["length"])
    theta = math.radians(float(case["angle_deg"]))
    half = length / 2
    heading = f"({theta!r} + ({kappa!r})*(s - {half!r}))"  # θ(s)
    doc = {"type": "expressions", "pieces": [{"s": [0.0, length], "x": [
        f"{x0!r} + (sin{heading} - ({math.sin(theta)!r}))/({kappa!r})",
        f"{y0!r} + (({math.cos(theta)!r}) - cos{heading})/({kappa!r})"]}]}
    return path_from_document(doc, name)
