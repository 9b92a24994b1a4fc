"""The robot figures draw the data they are given (hand-made responses)."""

import control as ct
import numpy as np

from mrac_control.twr.plots.robot import plot_robot_paths
from mrac_control.twr.plots.responses import plot_gains


def _response(outputs, labels, states=None, state_labels=None):
    t = np.linspace(0.0, 1.0, 5)
    states = np.zeros((0, t.size)) if states is None else states
    return ct.TimeResponseData(t, np.asarray(outputs), states,
                               np.ones((1, t.size)), output_labels=labels,
                               state_labels=state_labels or [],
                               input_labels=["r[0]"], issiso=False)


def test_paths_and_waypoints_are_drawn_where_they_are():
    t = np.linspace(0.0, 1.0, 5)
    resp = _response([t, 2 * t, t + 0.1, 2 * t - 0.1],
                     ["x_b", "y_b", "x_a", "y_a"])

    class Path:
        waypoints = np.array([[0.0, 5.0], [1.0, 6.0], [2.0, 7.0]])

    fig = plot_robot_paths(resp, Path())
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    np.testing.assert_array_equal(lines["TWR B (reference)"].get_xydata(),
                                  np.c_[t, 2 * t])
    np.testing.assert_array_equal(lines["TWR A"].get_xydata(),
                                  np.c_[t + 0.1, 2 * t - 0.1])
    np.testing.assert_array_equal(lines["waypoints"].get_xydata(),
                                  Path.waypoints)
    assert ax.xaxis.get_gridlines()[0].get_visible()
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"


def test_gain_panels_have_their_grid_and_labels():
    t = np.linspace(0.0, 1.0, 5)
    # the paper's layout: K1 (2 x 3), K2 (2 x 3) as states of law 'mrac'
    labels = ([f"mrac_K1[{j},{i}]" for j in range(2) for i in range(3)]
              + [f"mrac_K2[{j},{i}]" for j in range(2) for i in range(3)])
    states = np.outer(np.arange(12.0), 1 + t)
    resp = _response(np.zeros((1, t.size)), ["r[0]"], states, labels)
    fig = plot_gains(resp, "mrac")
    top, bottom = fig.axes[:2]
    assert top.get_ylabel() == "K1" and bottom.get_ylabel() == "K2"
    assert top.xaxis.get_gridlines()[0].get_visible()
    assert bottom.yaxis.get_gridlines()[0].get_visible()
    assert top.get_title() == "Adaptive gains"
    assert bottom.get_xlabel() == "time [s]"


def test_path_overlay_marks_each_start():
    from mrac_control.twr.studies.comparison import plot_path_overlay
    t = np.linspace(0.0, 1.0, 5)
    labels = ["x_b", "y_b", "x_a", "y_a"]
    a = _response([t, 2 * t, t + 1.0, -t], labels)
    b = _response([t, 2 * t, 3 - t, t * t], labels)
    ax = plot_path_overlay({"one": a, "two": b}).axes[0]
    points = [line.get_xydata() for line in ax.get_lines()
              if line.get_marker() == "o"]
    # the reference's start, then each controller's
    np.testing.assert_array_equal(np.vstack(points), [[0.0, 0.0], [1.0, 0.0],
                                                      [3.0, 0.0]])
    paths = {line.get_label(): line.get_xydata() for line in ax.get_lines()}
    np.testing.assert_array_equal(paths["two"], np.c_[3 - t, t * t])
    assert ax.get_title() == "Paths of TWR A: "
