"""Exported animations open in a real browser: headless Chromium shows the robot, and it moves."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.trajectory import plan

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--window-size=900,700"]


def screenshot(html, target, budget_ms: int, profile) -> np.ndarray:
    import matplotlib.image

    subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
                    f"--screenshot={target}", html.as_uri()], check=True, capture_output=True, timeout=120)
    return matplotlib.image.imread(str(target))[:, :, :3]


@pytest.fixture(scope="module")
def page(tmp_path_factory, planar):
    from pmsing.cli.view_command import animate

    folder = tmp_path_factory.mktemp("page")
    path = load_path("thesis:2")
    html = folder / "motion.html"
    summary = animate(planar, path, plan(planar, path, "time-optimal", grid_points=300), str(html))
    assert summary["frames"] > 20 and html.stat().st_size > 100_000
    return html


def test_page_is_standalone(page):
    text = page.read_text()
    assert "<script" in text and "http://127.0.0.1" not in text.split("<script", 1)[0]


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it)")
def test_browser_shows_the_robot_and_it_moves(page, tmp_path):
    first = screenshot(page, tmp_path / "a.png", 150, tmp_path / "profile-a")
    later = screenshot(page, tmp_path / "b.png", 2500, tmp_path / "profile-b")
    h, w, _ = first.shape
    centre = first[h // 4: 3 * h // 4, w // 4: 3 * w // 4]
    # The background is a vertical blue gradient: in every row it is one colour. The robot, the path
    # and the markers break that in the central region.
    row_spread = np.abs(centre - np.median(centre, axis=1, keepdims=True)).max(axis=2)
    assert np.mean(row_spread > 0.08) > 0.002
    assert np.mean(np.abs(first - later).max(axis=2) > 0.08) > 0.0005  # the animation moved the robot
