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


#: Frames per second of exported animations, and at most this many frames (a longer motion plays faster).
ANIMATION_FPS = 30
MAX_ANIMATION_FRAMES = 6000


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
        import defusedxml.ElementTree as safe_et

        from ..model.urdf_checks import captured_stderr, check_mesh_file

        # Every mesh is checked (size, Collada textures, safe XML) before Pinocchio's loader reads it;
        # the filenames were confined and made absolute when the robot file was read.
        for mesh in safe_et.fromstring(robot.robot_file.urdf_text).iter("mesh"):
            check_mesh_file(mesh.get("filename", ""))
        try:
            with captured_stderr():
                self.visual_model = pin.buildGeomFromUrdfString(robot.model, robot.robot_file.urdf_text,
                                                                pin.GeometryType.VISUAL)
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

    def animate(self, configurations: Sequence[np.ndarray], times: Sequence[float]) -> None:
        """Record an animation clip (resampled at ANIMATION_FPS) that loops on the page."""
        from meshcat.animation import Animation

        animation = Animation(default_framerate=ANIMATION_FPS)
        times = np.asarray(times, dtype=float)
        frame_times = np.arange(0.0, times[-1] + 1e-12, 1.0 / ANIMATION_FPS) \
            if times[-1] * ANIMATION_FPS <= MAX_ANIMATION_FRAMES else np.linspace(0.0, times[-1], MAX_ANIMATION_FRAMES)
        for frame, t in enumerate(frame_times):
            k = int(np.clip(np.searchsorted(times, t), 0, len(configurations) - 1))
            with animation.at_frame(self.viewer, frame) as target:
                for node, transform in self.node_transforms(configurations[k]):
                    target[node].set_transform(transform)
        self.viewer.set_animation(animation, play=True, repetitions=1000)

    def frame_camera(self, points: np.ndarray, top_view: bool) -> None:
        """Aim the camera at the points' centre; a top view for planar robots, oblique otherwise."""
        import meshcat.transformations as tf

        points = np.asarray(points, dtype=float)
        centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        size = max(float(np.ptp(points, axis=0).max()), 0.3)
        self.viewer["/Cameras/default"].set_transform(tf.translation_matrix(centre))
        # The camera's position is given in meshcat's y-up "rotated" frame.
        position = [0.0, 1.6 * size, 0.001] if top_view else [2.2 * size, 1.6 * size, 2.2 * size]
        self.viewer["/Cameras/default/rotated/<object>"].set_property("position", position)
        self.viewer["/Grid"].set_property("visible", not top_view)
        self.viewer["/Axes"].set_property("visible", False)

    def save_html(self, filename: str | os.PathLike[str]) -> None:
        from ..files import write_text

        write_text(filename, self.viewer.static_html(), "page")


def task_point(robot: ClosedChainRobot, x: np.ndarray) -> np.ndarray:
    """3-D point of the task frame for drawing: the translation part of x."""
    x = np.asarray(x, dtype=float)
    if robot.task.coordinate_size == 7:
        return x[:3]
    point = np.zeros(3)
    axes = getattr(robot.task, "axes", ("x", "y", "z")[: x.size])
    for value, axis in zip(x, axes):
        point["xyz".index(axis)] = value
    return point


def export_motion_html(robot: ClosedChainRobot, path_points: np.ndarray, configurations: Sequence[np.ndarray],
                       times: Sequence[float], filename: str | os.PathLike[str],
                       trace_points: Optional[np.ndarray] = None, singular_points: Sequence[np.ndarray] = ()) -> RobotView:
    """Write a standalone page animating the motion along the path (recorded offline: no server)."""
    view = RobotView(robot, offline=True)
    points = np.array([task_point(robot, x) for x in path_points])
    view.add_line("path", points, 0x2266cc)
    if trace_points is not None and len(trace_points):
        view.add_line("trace", np.array([task_point(robot, x) for x in trace_points]), 0x22aa44)
    if len(singular_points):
        view.add_markers("singular", [task_point(robot, x) for x in singular_points], 0xdd2222)
    planar = bool(np.allclose(points[:, 2], 0.0))
    # Frame the whole machine: the path plus the robot's base region.
    pin.framesForwardKinematics(robot.model, view._data, configurations[0])
    joints = np.array([view._data.oMi[j].translation for j in range(1, robot.model.njoints)])
    view.frame_camera(np.vstack([points, joints]), top_view=planar)
    view.display(configurations[0])
    view.animate(configurations, times)
    view.save_html(filename)
    return view
