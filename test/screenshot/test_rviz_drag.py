"""A person drags the goal marker in RViz and the arm follows (real time, task_space.launch).

Starts its own Xvfb (a free display) and `roslaunch panda_sim task_space.launch rviz:=true` on its
own ROS master (a free port), in real time (sim.launch's default, lockstep off). Once RViz shows
the interactive marker, the x move-axis arrow that points towards the viewer is found from the
screen's pixels (the left-most saturated red blob of the 3D view: in rviz/features.rviz's view the
+x arrow sticks out to the left of the marker), and xdotool drags it 40 px to the left with the
mouse, in small steps over about 1.5 s. The controller takes the goal on MOUSE_UP.

Checked from the test process (rospy on the launch's master), on task_space.launch's
defaults (the realistic plant, the tuned profile): the controller's goal
(/panda_controller/goal) moved more than 5 cm, the end effector (tip_state's O_T_EE) then came
within 1 cm of it at most 5 s of simulated time (robot_state.time) after the mouse was
released, and the robot never went into REFLEX (robot_state.robot_mode 4). Prints the figures,
the real-time factor over the follow among them, and saves out/screenshots/drag_before.png and
drag_after.png.

PANDA_SIM_DRAG_LAUNCH_ARGS (development only) appends roslaunch args, e.g. "plant:=gazebo".
"""
import os
import select
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest

from panda_sim.model import robot_modes
from panda_sim.ros import processes

from test_rviz_screenshot import colour_counts, view_3d

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
OUT = os.path.join(ROOT, "out", "screenshots")
SCREEN_W, SCREEN_H = 1280, 800
VIEW_X0, VIEW_Y0 = 370, 70          # view_3d's top-left corner on the screen
TOOLS = ("Xvfb", "xdotool", "xwd", "convert", "roslaunch")
RENDER_TIMEOUT_S = 150.0            # RViz with software GL on a loaded 2-core machine
GOAL_TIMEOUT_S = 10.0
FOLLOW_TIMEOUT_S = 60.0            # wall time; the bound is on simulated time
REACH_M = 0.01
REACH_SIM_S = 5.0
DRAG_PX = 40
DRAG_STEPS = 20
MIN_GOAL_DISPLACEMENT_M = 0.05
STATE_NS = "/panda_simulator/custom_franka_state_controller/"


def start_xvfb():
    """Xvfb on the first free display (it writes the number on -displayfd)."""
    rd, wr = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(wr), "-screen", "0",
                             f"{SCREEN_W}x{SCREEN_H}x24", "-nolisten", "tcp"],
                            pass_fds=(wr,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(wr)
    text = b""
    deadline = time.monotonic() + 20.0
    while not text.endswith(b"\n") and time.monotonic() < deadline:
        ready, _, _ = select.select([rd], [], [], 1.0)
        if ready:
            chunk = os.read(rd, 16)
            if not chunk:
                break
            text += chunk
    os.close(rd)
    if not text.strip().isdigit():
        proc.kill()
        pytest.fail(f"Xvfb did not report a display number (got {text!r})")
    return proc, ":" + text.decode().strip()


def grab(display, path=None):
    """The screen as an (h, w, 3) int array; also saved as a PNG when path is given."""
    xwd = subprocess.run(["xwd", "-root", "-silent", "-display", display], capture_output=True,
                         check=True, timeout=30).stdout
    raw = subprocess.run(["convert", "xwd:-", "-depth", "8", "rgb:-"], input=xwd,
                         capture_output=True, check=True, timeout=30).stdout
    if path is not None:
        subprocess.run(["convert", "xwd:-", path], input=xwd, check=True, timeout=30)
    return np.frombuffer(raw, dtype=np.uint8).reshape(SCREEN_H, SCREEN_W, 3).astype(int)


def find_x_arrow(img):
    """Screen point (x, y) on the marker's +x move-axis arrowhead, or None.

    The arrowhead is the left-most saturated red in the 3D view; of the 20 px wide band from
    there, the column with the most red pixels is the cone's base (its widest part), and the
    press point is the median height of that column's red pixels."""
    v = view_3d(img)
    r, g, b = v[..., 0], v[..., 1], v[..., 2]
    red = (r > 140) & (g < 70) & (b < 70)
    ys, xs = np.nonzero(red)
    if len(xs) < 40:
        return None
    band = xs < xs.min() + 20
    cols, counts = np.unique(xs[band], return_counts=True)
    if counts.max() < 4:            # a stray line, not a cone
        return None
    col = int(cols[np.argmax(counts)])
    y = int(np.median(ys[xs == col]))
    return VIEW_X0 + col, VIEW_Y0 + y


def xdo(display, *args):
    subprocess.run(["xdotool", *[str(a) for a in args]], check=True, timeout=10,
                   env=dict(os.environ, DISPLAY=display))


class Graph:
    """What the test process hears from the launch's graph (rospy callbacks, one lock)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.goal_m = None
        self.ee_m = None
        self.n_tip = 0
        self.robot_mode = None
        self.sim_time_s = None
        self.reflex_at_s = None
        self.feedback = []

    def on_goal(self, msg):
        p = msg.pose.position
        with self.lock:
            self.goal_m = np.array([p.x, p.y, p.z])

    def on_tip(self, msg):
        with self.lock:
            self.ee_m = np.array(msg.O_T_EE[12:15])   # column-major: translation at 12..14
            self.n_tip += 1

    def on_state(self, msg):
        with self.lock:
            self.robot_mode = msg.robot_mode
            self.sim_time_s = msg.time
            if msg.robot_mode == robot_modes.REFLEX and self.reflex_at_s is None:
                self.reflex_at_s = time.monotonic()

    def on_feedback(self, msg):
        with self.lock:
            self.feedback.append((msg.event_type, msg.control_name))

    def snapshot(self):
        with self.lock:
            return (None if self.goal_m is None else self.goal_m.copy(),
                    None if self.ee_m is None else self.ee_m.copy(), self.n_tip)


@pytest.fixture
def graph():
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        pytest.fail(f"the drag test needs {', '.join(missing)} on PATH (tools/apt-packages.txt: "
                    "xvfb, xdotool, x11-apps, imagemagick; source tools/env.sh for roslaunch)")
    os.makedirs(OUT, exist_ok=True)
    xvfb, display = start_xvfb()
    port = processes.free_port()
    uri = f"http://localhost:{port}"
    log_path = os.path.join(OUT, "drag_roslaunch.log")
    extra = os.environ.get("PANDA_SIM_DRAG_LAUNCH_ARGS", "").split()
    log = open(log_path, "w")
    launch = subprocess.Popen(
        ["roslaunch", "-p", str(port), "panda_sim", "task_space.launch", "rviz:=true", *extra],
        env=dict(os.environ, DISPLAY=display, ROS_MASTER_URI=uri), stdout=log,
        stderr=subprocess.STDOUT, start_new_session=True)
    try:
        os.environ["ROS_MASTER_URI"] = uri
        import rosgraph
        import rospy
        from geometry_msgs.msg import PoseStamped
        from visualization_msgs.msg import InteractiveMarkerFeedback

        from panda_sim.msg import EndPointState, RobotState
        deadline = time.monotonic() + 60.0
        while not rosgraph.Master("/drag_test").is_online():
            if time.monotonic() > deadline or launch.poll() is not None:
                pytest.fail(f"no ROS master at {uri} (log: {log_path})")
            time.sleep(0.5)
        rospy.init_node("rviz_drag_test", anonymous=True, disable_signals=True)
        g = Graph()
        subs = [rospy.Subscriber("/panda_controller/goal", PoseStamped, g.on_goal),
                rospy.Subscriber(STATE_NS + "tip_state", EndPointState, g.on_tip, queue_size=1),
                rospy.Subscriber(STATE_NS + "robot_state", RobotState, g.on_state,
                                 queue_size=1),
                rospy.Subscriber("/basic_control/feedback", InteractiveMarkerFeedback,
                                 g.on_feedback)]
        g.display, g.launch, g.log_path = display, launch, log_path
        yield g
        for s in subs:
            s.unregister()
    finally:
        processes.stop(launch)
        log.close()
        xvfb.terminate()
        xvfb.wait(timeout=10)


def test_dragging_the_marker_in_rviz_moves_the_arm(graph, capsys):
    g = graph
    # RViz is up when the 3D view shows the marker's rings and the arrowhead can be found
    t0 = time.monotonic()
    handle = None
    while time.monotonic() - t0 < RENDER_TIMEOUT_S:
        assert g.launch.poll() is None, f"roslaunch ended early (log: {g.log_path})"
        img = grab(g.display)
        counts = colour_counts(view_3d(img))
        goal_m, ee_m, _ = g.snapshot()
        if (min(counts["red"], counts["green"], counts["blue"]) > 40 and goal_m is not None
                and ee_m is not None):
            handle = find_x_arrow(img)
            if handle is not None:
                break
        time.sleep(2.0)
    assert handle is not None, (f"RViz did not show the marker with its +x arrow within "
                                f"{RENDER_TIMEOUT_S:.0f} s: colours {counts}, goal {goal_m}, "
                                f"EE {ee_m} (log: {g.log_path})")
    render_s = time.monotonic() - t0
    time.sleep(2.0)                  # a few more RViz frames with the final marker pose
    handle = find_x_arrow(grab(g.display, os.path.join(OUT, "drag_before.png"))) or handle
    goal0, ee0, n0 = g.snapshot()
    rate_t0 = time.monotonic()

    # drag like a person: hover, press, move left in small steps, release
    x, y = handle
    xdo(g.display, "mousemove", "--sync", x, y)
    time.sleep(1.0)
    xdo(g.display, "mousedown", 1)
    time.sleep(0.5)
    step = DRAG_PX / DRAG_STEPS
    for i in range(1, DRAG_STEPS + 1):
        xdo(g.display, "mousemove", "--sync", round(x - i * step), y)
        time.sleep(0.06)
    time.sleep(0.5)
    xdo(g.display, "mouseup", 1)
    released = time.monotonic()
    with g.lock:
        released_sim_s = g.sim_time_s

    goal1 = goal0
    while time.monotonic() - released < GOAL_TIMEOUT_S:
        goal1 = g.snapshot()[0]
        if np.linalg.norm(goal1 - goal0) > MIN_GOAL_DISPLACEMENT_M:
            break
        time.sleep(0.1)
    time.sleep(0.3)                  # the controller publishes its goal at 50 Hz
    goal1 = g.snapshot()[0]
    goal_disp_m = float(np.linalg.norm(goal1 - goal0))
    with g.lock:
        controls = sorted(set(g.feedback))
    assert goal_disp_m > MIN_GOAL_DISPLACEMENT_M, (
        f"the goal moved {100 * goal_disp_m:.1f} cm after dragging from {handle} "
        f"{DRAG_PX} px left (marker feedback (event, control): {controls})")
    goal_t = time.monotonic()

    # the arm follows: within REACH_M at most REACH_SIM_S of simulated time after the release
    within_s = {0.02: None, REACH_M: None}     # simulated seconds from the release
    dist_m = float(np.linalg.norm(ee0 - goal1))
    sim_s = 0.0
    while time.monotonic() - goal_t < FOLLOW_TIMEOUT_S and sim_s <= REACH_SIM_S:
        ee = g.snapshot()[1]
        with g.lock:
            sim_s = g.sim_time_s - released_sim_s
        dist_m = float(np.linalg.norm(ee - goal1))
        for tol in within_s:
            if within_s[tol] is None and dist_m < tol:
                within_s[tol] = sim_s
        if within_s[REACH_M] is not None:
            break
        time.sleep(0.02)
    rtf = sim_s / max(time.monotonic() - released, 1e-9)
    _, ee1, n1 = g.snapshot()
    rate_hz = (n1 - n0) / (time.monotonic() - rate_t0)
    grab(g.display, os.path.join(OUT, "drag_after.png"))
    travel_m = float(np.linalg.norm(ee1 - ee0))
    with g.lock:
        reflex_s = None if g.reflex_at_s is None else g.reflex_at_s - released
        mode = g.robot_mode
    fmt = lambda s: "-" if s is None else f"{s:.1f} s"  # noqa: E731
    with capsys.disabled():
        print(f"\nrviz drag: RViz up after {render_s:.0f} s, handle at {handle}; goal moved "
              f"{100 * goal_disp_m:.1f} cm {np.round(goal1 - goal0, 3).tolist()} m; EE travel "
              f"{100 * travel_m:.1f} cm, final distance {1e3 * dist_m:.1f} mm; within 2 cm "
              f"after {fmt(within_s[0.02])}, 1 cm after {fmt(within_s[REACH_M])} of simulated "
              f"time from the release; real-time factor {rtf:.2f}; states seen {rate_hz:.0f}/s; "
              f"robot_mode {mode}"
              + ("" if reflex_s is None else f", REFLEX {reflex_s:+.1f} s from release"))
    assert reflex_s is None, (
        f"the robot went into REFLEX {abs(reflex_s):.1f} s "
        f"{'before' if reflex_s < 0 else 'after'} the mouse was released (robot_state "
        f"robot_mode 4; the reflex's reason is in {g.log_path})")
    assert within_s[REACH_M] is not None, (
        f"the arm did not reach the dragged goal: EE travelled {100 * travel_m:.1f} cm, still "
        f"{1e3 * dist_m:.1f} mm from the goal {sim_s:.1f} s of simulated time after the release "
        f"(goal moved {100 * goal_disp_m:.1f} cm; log: {g.log_path})")
