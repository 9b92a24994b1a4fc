"""Figures of a realistic robot: true path, measurements, wheels.

Every function returns the `matplotlib.figure.Figure`; none calls
``plt.show()``.
"""

import matplotlib.pyplot as plt
import numpy as np

from .responses import figure_and_axes
from ..metrics.signals import signal
from ..metrics.true_error import true_position_error

__all__ = ["plot_robot_paths", "plot_wheel_speeds"]


def plot_robot_paths(response, trajectory=None, ax=None):
    """Draw B's path, A's true path and A's measured positions.

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `mrac_control.twr.simulate` (with a realistic robot
        A it has the outputs ``x_a_true, y_a_true``).
    trajectory : Trajectory, optional
        If it has waypoints, they are marked.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    fig, ax = figure_and_axes(ax, figsize=(6, 6))
    labels = list(response.output_labels)
    ax.plot(signal(response, "x_b"), signal(response, "y_b"), "--",
            label="TWR B (reference)")
    if "x_a_true" in labels:
        ax.plot(signal(response, "x_a"), signal(response, "y_a"), ".",
                markersize=2, alpha=0.4, label="TWR A measured")
        ax.plot(signal(response, "x_a_true"), signal(response, "y_a_true"),
                label="TWR A (true)")
    else:
        ax.plot(signal(response, "x_a"), signal(response, "y_a"),
                label="TWR A")
    points = getattr(trajectory, "waypoints", None)
    if points is not None:
        ax.plot(points[:, 0], points[:, 1], "ks", markersize=5,
                label="waypoints")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Paths on the ground")
    return fig


def plot_wheel_speeds(response, limit=None, fig=None):
    """Draw the wheel-speed commands and the true position error.

    Parameters
    ----------
    response : control.TimeResponseData
        A response with the outputs ``w_R, w_L`` of a realistic robot.
    limit : float, optional
        Wheel-speed limit (rad/s) drawn as dashed lines.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    if fig is None:
        fig = plt.figure(figsize=(8, 5))
    else:
        fig.clear()
    axes = fig.subplots(2, 1, sharex=True)
    time = np.asarray(response.time)
    for label in ("w_R", "w_L"):
        axes[0].plot(time, signal(response, label), label=label)
    if limit is not None:
        for sign in (1, -1):
            axes[0].axhline(sign * limit, color="k", linestyle="--",
                            linewidth=0.8)
    axes[0].set_ylabel("wheel speed [rad/s]")
    axes[0].legend(loc="best")
    axes[0].grid(True)
    axes[1].plot(time, true_position_error(response))
    axes[1].set_ylabel("true position error [m]")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(True)
    fig.tight_layout()
    return fig
