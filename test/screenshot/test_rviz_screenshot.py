"""RViz under Xvfb shows the robot and the interactive marker (the image is checked).

Run by tools/test.sh with pytest; it starts task_space.launch with RViz through
tools/screenshot.sh (its own Xvfb and ROS master) and saves the image in
out/screenshots/task_space.png for a user to look at.
"""
import os
import subprocess

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
OUT = os.path.join(ROOT, "out", "screenshots")


def load_rgb(path):
    size = subprocess.run(["identify", "-format", "%w %h", path], capture_output=True,
                          text=True, check=True).stdout.split()
    w, h = int(size[0]), int(size[1])
    raw = subprocess.run(["convert", path, "-depth", "8", "rgb:-"], capture_output=True,
                         check=True).stdout
    return np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3).astype(int)


def colour_counts(img):
    """Pixels of the robot's white links and of the marker's red, green and blue rings."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        "white": int(np.sum((r > 200) & (g > 200) & (b > 200))),
        "red": int(np.sum((r > 150) & (g < 90) & (b < 90))),
        "green": int(np.sum((g > 120) & (r < 90) & (b < 90))),
        "blue": int(np.sum((b > 150) & (r < 90) & (g < 90))),
    }


def view_3d(img):
    """The 3D view of rviz/*.rviz's layout: right of the 340 px display panel, below the
    toolbar, above the status bar."""
    return img[70:680, 370:1000]


def test_rviz_shows_the_robot_and_the_goal_marker():
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, "task_space.png")
    if os.path.exists(path):
        os.unlink(path)
    subprocess.run(["bash", os.path.join(ROOT, "tools", "screenshot.sh"), "task_space.launch",
                    path, "60"], check=True, timeout=180)
    counts = colour_counts(view_3d(load_rgb(path)))
    assert counts["white"] > 3000, f"no robot in the 3D view: {counts}"
    for c in ("red", "green", "blue"):
        assert counts[c] > 40, f"no interactive marker ({c} ring) in the 3D view: {counts}"


def test_the_checker_rejects_an_empty_view():
    # a uniform RViz-grey view has neither robot nor marker
    img = np.full((800, 1280, 3), 48)
    counts = colour_counts(view_3d(img))
    assert counts["white"] == 0 and counts["red"] == counts["green"] == counts["blue"] == 0
