"""Exported animations open in a real browser: headless Chromium shows the robot centred and filling
the view, seen the right way up, and it moves."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.trajectory import plan

from conftest import ROBOTS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
WIDTH, HEIGHT = 900, 700
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", f"--window-size={WIDTH},{HEIGHT}"]
#: The page's uniform background (pmsing.views.meshcat_view.BACKGROUND) and meshcat's control bar.
BACKGROUND = np.array([0.96, 0.97, 0.98])
CONTROL_BAR_ROWS = 24
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it)")


def screenshot(html, target, budget_ms: int, profile, query: str = "") -> np.ndarray:
    import matplotlib.image

    subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
                    f"--screenshot={target}", html.as_uri() + query], check=True, capture_output=True, timeout=120)
    return matplotlib.image.imread(str(target))[:, :, :3]


def foreground(image: np.ndarray) -> np.ndarray:
    """Pixels that are not the page's background (meshcat's control bar at the top excluded)."""
    mask = np.abs(image - BACKGROUND).max(axis=2) > 0.08
    mask[:CONTROL_BAR_ROWS] = False
    return mask


@pytest.fixture(scope="module")
def pages(tmp_path_factory, planar, stewart):
    from pmsing.cli.view_command import animate

    folder = tmp_path_factory.mktemp("page")
    out = {}
    stewart_path = load_path(str(ROBOTS / "paths" / "stewart_through_singularity.yaml"))
    for name, robot, path in (("leg pair", planar, load_path("thesis:2")), ("stewart", stewart, stewart_path)):
        html = folder / f"{name.replace(' ', '_')}.html"
        summary = animate(robot, path, plan(robot, path, "time-optimal", grid_points=300), str(html), force_colours=True)
        assert summary["playback_s"] >= 5.9 and summary["speed"] < 1  # slow motion by default
        out[name] = html
    return out


def test_page_is_standalone(pages):
    for html in pages.values():
        text = html.read_text()
        assert "<script" in text and "http://127.0.0.1" not in text.split("<script", 1)[0]
        assert "pmsingMotion" in text and "MeshCat.Viewer" in text


@needs_chromium
@pytest.mark.parametrize("name", ["leg pair", "stewart"])
def test_robot_is_centred_and_fills_the_view(pages, tmp_path, name):
    """Robot only (?legend=0&grid=0): the foreground's centroid lies in the middle third of the frame
    both ways, and it covers at least 5 % of the frame."""
    image = screenshot(pages[name], tmp_path / "robot.png", 1500, tmp_path / "profile", "?legend=0&grid=0")
    assert image.shape[:2] == (HEIGHT, WIDTH)
    mask = foreground(image)
    rows, columns = np.nonzero(mask)
    assert mask.mean() >= 0.05, f"{name}: the robot covers {mask.mean():.1%} of the frame"
    assert WIDTH / 3 <= columns.mean() <= 2 * WIDTH / 3 and HEIGHT / 3 <= rows.mean() <= 2 * HEIGHT / 3, \
        f"{name}: centroid at ({columns.mean():.0f}, {rows.mean():.0f}) px"


@needs_chromium
def test_planar_robot_is_seen_in_its_plane(pages, tmp_path):
    """The leg pair's two base joints lie on y = 0, 1 m apart along x: seen in the plane with x to the
    right, the robot spans most of the frame's width and the left and right ends are at the same height."""
    image = screenshot(pages["leg pair"], tmp_path / "plane.png", 1500, tmp_path / "profile", "?legend=0&grid=0")
    mask = foreground(image)
    columns = np.flatnonzero(mask.any(axis=0))
    assert columns[-1] - columns[0] > 0.7 * WIDTH  # x runs across the screen, not into it
    left = np.flatnonzero(mask[:, columns[0] + 3]).mean()
    right = np.flatnonzero(mask[:, columns[-1] - 3]).mean()
    assert abs(left - right) < 0.03 * HEIGHT  # symmetric bases: no roll of the view


@needs_chromium
def test_page_shows_legend_and_readout_and_moves(pages, tmp_path):
    first = screenshot(pages["leg pair"], tmp_path / "a.png", 150, tmp_path / "profile-a")
    later = screenshot(pages["leg pair"], tmp_path / "b.png", 2500, tmp_path / "profile-b")
    assert np.mean(np.abs(first - later).max(axis=2) > 0.08) > 0.0005  # the animation moved the robot
    dom = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile-c'}", "--virtual-time-budget=1500",
                          "--dump-dom", pages["leg pair"].as_uri()], check=True, capture_output=True, timeout=120,
                         text=True).stdout
    assert "pmsing-legend" in dom and "singular positions" in dom and "path r(s)" in dom
    assert "slow motion" in dom and " s = " in dom and "t = " in dom
