"""`pmsing demo`, `pmsing view` and `pmsing animate` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import PLANAR, ROBOTS


def run(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=timeout)


def test_demo_writes_plot_and_animation(tmp_path):
    result = run("demo", "--out", str(tmp_path / "demo"), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout[result.stdout.index("{"):])
    assert summary["trackable"] and summary["reached_end"] and summary["max_deviation"] < 2e-3
    assert summary["elapsed_s"] < 60
    for key in ("phase_plane_png", "animation_html", "trajectory_json"):
        assert (tmp_path / "demo").joinpath(summary[key].rsplit("/", 1)[-1]).stat().st_size > 10_000


def test_view_serves_and_prints_url():
    result = run("view", str(PLANAR), "--seconds", "0.5")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("meshcat: http://127.0.0.1:")


def test_animate_stewart_simulated(tmp_path):
    traj = tmp_path / "t.json"
    spec = str(ROBOTS / "paths" / "stewart_through_singularity.yaml")
    stewart = str(ROBOTS / "stewart_platform.urdf")
    assert run("plan", stewart, "--path", spec, "--method", "time-optimal", "--margin", "0.5", "--grid", "300",
               "--out", str(traj)).returncode == 0
    html = tmp_path / "stewart.html"
    result = run("animate", stewart, "--path", spec, "--trajectory", str(traj), "--simulate", "--mass-scale", "1.1",
                 "--html", str(html), "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["frames"] > 10 and html.stat().st_size > 100_000


def _listening(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket the process listens on, from /proc (no ss or psutil needed)."""
    import os

    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = []
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with open(table) as stream:
            for line in stream.readlines()[1:]:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                if state == "0A" and inode in inodes:  # LISTEN
                    address, port = local.split(":")
                    out.append((address, int(port, 16)))
    return out


def _children(pid: int) -> list[int]:
    import os

    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stream:
                    if int(stream.read().rsplit(")", 1)[1].split()[1]) == pid:
                        found.append(int(entry))
            except (OSError, IndexError, ValueError):
                continue
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stream:
            return stream.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _start_view() -> tuple[subprocess.Popen, list[int]]:
    """``pmsing view`` running, once it printed its URL, and the pids of its children (the server)."""
    process = subprocess.Popen([sys.executable, "-m", "pmsing", "view", str(PLANAR), "--seconds", "60"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout.readline().startswith("meshcat: http://127.0.0.1:")
    return process, _children(process.pid)


def _wait_gone(pids: list[int], seconds: float = 10.0) -> bool:
    import time

    deadline = time.monotonic() + seconds
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not any(_alive(pid) for pid in pids)


def test_view_listens_on_localhost_only_and_stops_with_sigterm():
    import signal

    process, servers = _start_view()
    try:
        assert servers, "the viewer runs its server in a child process"
        sockets = [s for pid in servers + [process.pid] for s in _listening(pid)]
        assert len(sockets) >= 2  # the web server and the zmq socket
        loopback = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1, ::1 (little-endian hex)
        assert all(address in loopback for address, _ in sockets), sockets
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=20) == 0
        assert _wait_gone(servers), "the server outlived pmsing view"
    finally:
        if process.poll() is None:
            process.kill()


def test_server_stops_when_its_parent_is_killed():
    import signal

    process, servers = _start_view()
    try:
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)
        assert servers and _wait_gone(servers)
    finally:
        if process.poll() is None:
            process.kill()


def test_offline_exports_start_no_server(tmp_path):
    """demo and animate --html record the scene in process: no child process, no socket."""
    from pmsing import load_robot
    from pmsing.views.meshcat_view import RobotView

    view = RobotView(load_robot(PLANAR), offline=True)
    assert view.server is None
    view.save_html(tmp_path / "page.html")
    page = (tmp_path / "page.html").read_text()
    assert "new MeshCat.Viewer" in page
    assert page.count("handle_command_bytearray") >= 3  # one command per node object/transform: the robot is there


def test_phase_plane_figure_layout(tmp_path):
    """The legend lies outside the data (below the axes), --ylim clips the view only, the title names
    the path file without its directory, and an untrackable verdict's failure point is in the legend."""
    from pmsing import load_robot
    from pmsing.analysis import verify_path
    from pmsing.path import load_path
    from pmsing.views import plot_verification

    robot = load_robot(PLANAR)
    result = verify_path(robot, load_path("thesis:1"), grid_points=300)
    figure = plot_verification(result, tmp_path / "p1.png", ylim=40)
    ax = figure.axes[0]
    figure.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.y1 < ax.get_window_extent().y0  # entirely below the plotting area
    assert ax.get_ylim() == (0.0, 40.0)
    assert result.plane.uvc[result.plane.admissible].max() > 40  # the analysis itself is not clipped
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("failure at s = -0.59") for t in labels) and "tangency/critical point" in labels
    spec = ROBOTS / "paths" / "planar_away_from_singularity.yaml"
    figure = plot_verification(verify_path(robot, load_path(str(spec)), grid_points=300), tmp_path / "p2.png")
    assert figure.axes[0].get_title().startswith("planar_away_from_singularity.yaml on planar_2rpr")
    assert (tmp_path / "p1.png").stat().st_size > 20_000
