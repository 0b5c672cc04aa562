"""meshcat views of a robot from its URDF visual geometry: live (served on localhost) or exported as a
standalone HTML page that animates a planned or simulated motion offline.

The exported page embeds the viewer (meshcat's ``static_html``), the robot, the path as a line, the
end effector's actual trace, the singular positions as red spheres, and an animation clip that plays
on load. Geometry comes from the URDF ``<visual>`` elements through Pinocchio's geometry model; only
primitive shapes and meshes that Pinocchio can resolve are shown.
"""

from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import PmsingError
from ..model import ClosedChainRobot


class ViewError(PmsingError):
    """The viewer could not be started or the page not written."""


#: Frames per second of exported animations, and at most this many frames (a longer clip plays faster).
ANIMATION_FPS = 30
MAX_ANIMATION_FRAMES = 6000
#: By default the motion plays for at least this long (s); --speed accepts (0, MAX_SPEED].
MIN_PLAYBACK_S = 6.0
MAX_SPEED = 100.0
#: Configurations sampled to frame the camera; views are at least MIN_VIEW_SIZE (m) across; a motion
#: whose points span less than PLANAR_TOLERANCE × its size in z is shown as planar.
FRAMING_SAMPLES = 60
MIN_VIEW_SIZE = 0.05
PLANAR_TOLERANCE = 1e-3
#: Overlays of planar views are drawn this fraction of the view's size above the plane.
OVERLAY_LIFT = 0.25
PATH_COLOUR, TRACE_COLOUR, SINGULAR_COLOUR = 0x2266CC, 0x22AA44, 0xDD2222
BACKGROUND = [0.96, 0.97, 0.98]


def _viewer(offline: bool, host: str = "127.0.0.1"):
    """A meshcat Visualizer: recording in process (``offline``), or on a localhost server of pmsing's."""
    try:
        import meshcat
    except ImportError:  # pragma: no cover - meshcat is a dependency
        raise ViewError("meshcat is not installed (pip install meshcat)") from None
    import contextlib
    import io

    from .meshcat_server import LocalServer, OfflineWindow

    if offline:
        return meshcat.Visualizer(window=OfflineWindow()), None
    try:
        server = LocalServer(host)
    except Exception as exc:  # the server process failed to start
        raise ViewError(f"could not start the meshcat server ({exc})") from None
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL; callers report it
            return meshcat.Visualizer(zmq_url=server.zmq_url), server
    except Exception as exc:
        server.stop()
        raise ViewError(f"could not connect to the meshcat server ({exc})") from None


class RobotView:
    """A robot in a meshcat scene."""

    def __init__(self, robot: ClosedChainRobot, viewer=None, offline: bool = False, host: str = "127.0.0.1") -> None:
        """``offline``: record the scene for :meth:`save_html` only (no server, no socket); otherwise a
        live server of pmsing's on ``host`` (127.0.0.1 unless asked), stopped by :meth:`close`."""
        from pinocchio.visualize import MeshcatVisualizer

        self.robot = robot
        try:
            self.visual_model = robot.visual_geometry()
        except PmsingError:
            raise
        except Exception as exc:
            detail = " ".join(str(exc).split())[:300]
            raise ViewError(f"{robot.robot_file.path}: visual geometry could not be loaded ({detail})") from None
        self.server = None
        if viewer is not None:
            self.viewer = viewer
        else:
            self.viewer, self.server = _viewer(offline, host)
        self.visualizer = MeshcatVisualizer(robot.model, pin.GeometryModel(), self.visual_model)
        self.visualizer.initViewer(viewer=self.viewer)
        self.visualizer.loadViewerModel(rootNodeName="robot")
        self._data = robot.model.createData()
        self._geometry_data = pin.GeometryData(self.visual_model)

    def __repr__(self) -> str:
        return f"RobotView({self.robot.name!r}, url={self.url!r})"

    def close(self) -> None:
        """Stop the live server, if this view started one."""
        if self.server is not None:
            self.server.stop()
            self.server = None

    def __enter__(self) -> "RobotView":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def url(self) -> str:
        return self.viewer.url()

    def display(self, q: np.ndarray) -> None:
        self.visualizer.display(q)

    def node_transforms(self, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """(meshcat node path, homogeneous transform) of every visual geometry at configuration q."""
        pin.forwardKinematics(self.robot.model, self._data, q)
        pin.updateGeometryPlacements(self.robot.model, self._data, self.visual_model, self._geometry_data)
        out = []
        for k, geometry in enumerate(self.visual_model.geometryObjects):
            node = self.visualizer.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
            out.append((node, self._geometry_data.oMg[k].homogeneous))
        return out

    def add_line(self, name: str, points: np.ndarray, colour: int) -> None:
        import meshcat.geometry as g

        vertices = np.asarray(points, dtype=np.float32).T
        self.viewer["overlays"][name].set_object(
            g.Line(g.PointsGeometry(vertices), g.LineBasicMaterial(color=colour, linewidth=3)))

    def add_markers(self, name: str, points: Sequence[np.ndarray], colour: int, radius: float = 0.012) -> None:
        import meshcat.geometry as g
        import meshcat.transformations as tf

        for k, p in enumerate(points):
            node = self.viewer["overlays"][name][str(k)]
            node.set_object(g.Sphere(radius), g.MeshLambertMaterial(color=colour))
            node.set_transform(tf.translation_matrix(np.asarray(p, dtype=float)))

    def animate(self, configurations: Sequence[np.ndarray], times: Sequence[float], speed: float = 1.0) -> np.ndarray:
        """Record an animation clip that loops on the page: ANIMATION_FPS frames per second of playback,
        the motion slowed down by ``speed`` (0.1: ten times slower). Returns the motion time of every
        frame (at most MAX_ANIMATION_FRAMES frames; a longer clip plays faster than asked)."""
        from meshcat.animation import Animation

        animation = Animation(default_framerate=ANIMATION_FPS)
        frame_times = animation_frame_times(float(np.asarray(times, dtype=float)[-1]), speed)
        for frame, k in enumerate(frame_samples(times, frame_times).tolist()):
            with animation.at_frame(self.viewer, frame) as target:
                for node, transform in self.node_transforms(configurations[k]):
                    target[node].set_transform(transform)
        self.viewer.set_animation(animation, play=True, repetitions=1000)
        return frame_times

    def actuator_nodes(self) -> list[list[str]]:
        """Per actuated joint, the meshcat nodes of the visual geometry its joint moves (the leg part
        the actuator drives), for colouring by force."""
        model = self.robot.model
        out = []
        for joint in self.robot.actuated_joints:
            nodes = []
            for g in self.visual_model.geometryObjects:
                # The link right after the joint, not links welded further on (an end effector).
                body = model.frames[g.parentFrame]
                previous = model.frames[body.parentFrame] if body.parentFrame < len(model.frames) else None
                if previous is not None and previous.type == pin.FrameType.JOINT and previous.name == joint:
                    nodes.append("meshcat/" + self.visualizer.getViewerNodeName(g, pin.GeometryType.VISUAL))
            out.append(nodes)
        return out

    def geometry_points(self, configurations: Sequence[np.ndarray]) -> np.ndarray:
        """Joint origins and visual-geometry origins over the given configurations (for framing)."""
        points = []
        for q in configurations:
            pin.forwardKinematics(self.robot.model, self._data, q)
            pin.updateGeometryPlacements(self.robot.model, self._data, self.visual_model, self._geometry_data)
            points.extend(self._data.oMi[j].translation.copy() for j in range(1, self.robot.model.njoints))
            points.extend(self._geometry_data.oMg[k].translation.copy() for k in range(len(self.visual_model.geometryObjects)))
        return np.array(points)

    def save_html(self, filename: str | os.PathLike[str], extra: str = "", title: str = "pmsing motion") -> None:
        from ..files import write_text

        window = self.viewer.window
        page = window.get_scene(extra, title) if hasattr(window, "tree") else self.viewer.static_html()
        write_text(filename, page, "page")


def animation_frame_times(duration: float, speed: float) -> np.ndarray:
    """Motion times of the frames of a clip: ANIMATION_FPS per second of playback at ``speed``."""
    step = speed / ANIMATION_FPS
    if duration / step + 1 <= MAX_ANIMATION_FRAMES:
        times = np.arange(0.0, duration + 1e-12, step)
        return times if times[-1] >= duration - 1e-12 else np.append(times, duration)
    return np.linspace(0.0, duration, MAX_ANIMATION_FRAMES)


def frame_samples(times: Sequence[float], frame_times: np.ndarray) -> np.ndarray:
    """The sample shown at each frame: the last one recorded at or before the frame's time."""
    times = np.asarray(times, dtype=float)
    return np.clip(np.searchsorted(times, frame_times + 1e-12) - 1, 0, times.size - 1)


def default_speed(duration: float) -> float:
    """Slow motion by default, so that the whole motion plays for at least MIN_PLAYBACK_S seconds
    (the thesis's motions last 0.15–0.6 s: a crossing would flash by); never faster than real time."""
    return 1.0 if not duration > 0 else min(1.0, duration / MIN_PLAYBACK_S)


def task_point(robot: ClosedChainRobot, x: np.ndarray) -> np.ndarray:
    """3-D point of the task frame for drawing: the translation part of x."""
    x = np.asarray(x, dtype=float)
    if robot.task.coordinate_size == 7:
        return x[:3]
    if robot.task.rotation_rows.stop:  # a planar pose (x, y, θ): the point (x, y, 0)
        return np.array([x[0], x[1], 0.0])
    point = np.zeros(3)
    axes = getattr(robot.task, "axes", ("x", "y", "z")[: x.size])
    for value, axis in zip(x, axes):
        point["xyz".index(axis)] = value
    return point


def export_motion_html(robot: ClosedChainRobot, path_points: np.ndarray, configurations: Sequence[np.ndarray],
                       times: Sequence[float], filename: str | os.PathLike[str],
                       trace_points: Optional[np.ndarray] = None, singular_points: Sequence[np.ndarray] = (),
                       speed: Optional[float] = None, path_s: Optional[Sequence[float]] = None,
                       forces: Optional[np.ndarray] = None, title: str = "") -> RobotView:
    """Write a standalone page animating the motion along the path (recorded offline: no server).

    ``speed``: playback speed (0.1 = ten times slower; default :func:`default_speed`). ``path_s``: s at
    each configuration, for the on-screen readout. ``forces``: actuator forces at each configuration
    (rows), to colour each actuator's moving part by its force relative to its limit.

    The camera frames the whole motion: planar robots are seen in their plane (orthographic, x to the
    right, y up); spatial ones obliquely from above with z up. The grid lies under the lowest point of
    the robot. A legend names the path, the trace and the singular positions.
    """
    from ..validation import check_number

    times = np.asarray(times, dtype=float)
    duration = float(times[-1]) if times.size else 0.0
    speed = default_speed(duration) if speed is None else check_number(speed, "speed", 0.0, MAX_SPEED, low_open=True,
                                                                       hint="e.g. 0.1 for ten times slower",
                                                                       error=ViewError)
    view = RobotView(robot, offline=True)
    points = np.array([task_point(robot, x) for x in path_points])
    trace = np.zeros((0, 3))
    if trace_points is not None and len(trace_points):
        trace = np.array([task_point(robot, x) for x in trace_points])
    singular = [task_point(robot, x) for x in singular_points]
    sample = list(configurations[:: max(1, len(configurations) // FRAMING_SAMPLES)]) + [configurations[-1]]
    everything = np.vstack([points, trace, view.geometry_points(sample)])
    lower, upper = everything.min(axis=0), everything.max(axis=0)
    size = max(float(np.max(upper - lower)), MIN_VIEW_SIZE)
    planar = bool(upper[2] - lower[2] <= PLANAR_TOLERANCE * size)
    # Seen from above, a planar robot's geometry would hide the path drawn in its plane: the overlays
    # are lifted towards the camera (an orthographic view does not move them on screen).
    lift = np.array([0.0, 0.0, OVERLAY_LIFT * size if planar else 0.0])
    view.add_line("path", points + lift, PATH_COLOUR)
    if len(trace):
        view.add_line("trace", trace + lift, TRACE_COLOUR)
    if singular:
        view.add_markers("singular", [p + lift for p in singular], SINGULAR_COLOUR, radius=0.012 * size)
    cell = 10.0 ** np.floor(np.log10(size / 3.0))  # a round grid cell: 3 to 30 cells across the robot
    floor = lower[2] - (0.02 * size if planar else 0.0)
    import meshcat.transformations as tf

    centre = 0.5 * (lower + upper)
    grid = tf.translation_matrix([centre[0], centre[1], floor]) @ np.diag([cell / 0.5, cell / 0.5, 1.0, 1.0])
    view.viewer["/Grid"].set_transform(grid)  # meshcat's grid: 40 cells of 0.5 m, in the z = 0 plane
    view.viewer["/Axes"].set_property("visible", False)
    for key in ("top_color", "bottom_color"):
        view.viewer["/Background"].set_property(key, BACKGROUND)
    view.display(configurations[0])
    frame_times = view.animate(configurations, times, speed)
    frame_index = frame_samples(times, frame_times)
    config = {
        "planar": planar, "lower": lower.tolist(), "upper": upper.tolist(), "fps": ANIMATION_FPS, "speed": speed,
        "duration": duration, "cell": cell, "frame_t": np.round(frame_times, 6).tolist(),
        "frame_s": None if path_s is None else np.round(np.asarray(path_s, dtype=float)[frame_index], 6).tolist(),
        "legend": [["path r(s)", _hex(PATH_COLOUR), "line"]]
        + ([["end effector's trace", _hex(TRACE_COLOUR), "line"]] if len(trace) else [])
        + ([["singular positions", _hex(SINGULAR_COLOUR), "dot"]] if singular else []),
        "title": title,
    }
    if forces is not None:
        usage = force_usage(np.asarray(forces, dtype=float)[frame_index], robot.force_min, robot.force_max)
        config["force_nodes"] = view.actuator_nodes()
        config["force_usage"] = np.round(usage, 3).tolist()
        config["actuators"] = list(robot.actuated_joints)
    view.save_html(filename, _motion_script(config), title=f"pmsing: {title}" if title else "pmsing motion")
    return view


def force_usage(forces: np.ndarray, force_min: np.ndarray, force_max: np.ndarray) -> np.ndarray:
    """|τ| relative to the limit on its side: τ/τ_max for τ ≥ 0, τ/τ_min for τ < 0 (1 at a limit);
    a zero limit on that side counts any force as beyond it."""
    with np.errstate(divide="ignore", invalid="ignore"):
        positive = np.where(force_max > 0, forces / np.where(force_max > 0, force_max, 1.0), np.inf)
        negative = np.where(force_min < 0, forces / np.where(force_min < 0, force_min, -1.0), np.inf)
    usage = np.where(forces >= 0, np.where(forces == 0, 0.0, positive), negative)
    return np.minimum(usage, 9.99)


def _hex(colour: int) -> str:
    return f"#{colour:06x}"


def _motion_script(config: dict) -> str:
    import json

    with open(os.path.join(os.path.dirname(__file__), "motion_page.js"), encoding="utf-8") as stream:
        script = stream.read()
    payload = json.dumps(config, allow_nan=False).replace("</", "<\\/")  # never closes the script element
    return f"<script>var pmsingMotion = {payload};\n{script}</script>"
