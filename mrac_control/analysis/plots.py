"""Figures of a tracking response (paper Figs. 3 and 4, and the gains).

Every function returns the `matplotlib.figure.Figure`; none calls
``plt.show()``.
"""

import matplotlib.pyplot as plt
import numpy as np

from ..gains import gain_trajectories
from .signals import signal

__all__ = ["plot_paths", "plot_postures", "plot_gains", "figure_and_axes"]


def figure_and_axes(ax=None, **kwargs):
    """Return (figure, axes): of `ax`, or new ones from ``plt.subplots``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.
    **kwargs
        Passed to `matplotlib.pyplot.subplots` when `ax` is None.

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes
    """
    if ax is None:
        return plt.subplots(**kwargs)
    return ax.figure, ax


def plot_paths(response, ax=None, labels=("TWR A", "TWR B (reference)")):
    """Draw the x-y paths of robots A and B (paper Fig. 3).

    Parameters
    ----------
    response : control.TimeResponseData
        Response with outputs ``x_a, y_a, x_b, y_b``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure when omitted.
    labels : tuple of 2 str, optional
        Legend entries of A and B.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    fig, ax = figure_and_axes(ax, figsize=(6, 6))
    for robot, label, style in (("b", labels[1], "--"), ("a", labels[0], "-")):
        x, y = signal(response, f"x_{robot}"), signal(response, f"y_{robot}")
        line, = ax.plot(x, y, style, label=label)
        ax.plot(x[0], y[0], "o", color=line.get_color(),
                label=f"{label}: start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax.legend(loc="best")
    ax.set_title("Trajectories of TWR A and TWR B")
    return fig


def plot_postures(response, fig=None):
    """Draw x, y, psi of robots A and B against time (paper Fig. 4).

    Parameters
    ----------
    response : control.TimeResponseData
        Response with outputs ``x_a, y_a, psi_a, x_b, y_b, psi_b``.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared); a new one when omitted.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    if fig is None:
        fig = plt.figure(figsize=(8, 7))
    else:
        fig.clear()
    axes = fig.subplots(3, 1, sharex=True)
    time = response.time
    for ax, (coord, unit) in zip(axes, (("x", "m"), ("y", "m"),
                                        ("psi", "rad"))):
        ax.plot(time, signal(response, f"{coord}_b"), "--", label="TWR B")
        ax.plot(time, signal(response, f"{coord}_a"), label="TWR A")
        ax.set_ylabel(f"{coord} [{unit}]")
        ax.grid(True)
    axes[0].legend(loc="best")
    axes[0].set_title("Posture of TWR A and TWR B")
    axes[-1].set_xlabel("time [s]")
    return fig


def plot_gains(response, law=None, fig=None):
    """Draw the adaptive gains K1 and K2 against time.

    Parameters
    ----------
    response : control.TimeResponseData
        Response whose states include the gains.
    law : str, optional
        Name of the law block if the response holds several.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, not shown: the caller shows or saves it.
    """
    K1, K2 = gain_trajectories(response, law)
    if fig is None:
        fig = plt.figure(figsize=(8, 6))
    else:
        fig.clear()
    axes = fig.subplots(2, 1, sharex=True)
    time = response.time
    for ax, K, name in ((axes[0], K1, "K1"), (axes[1], K2, "K2")):
        for j, i in np.ndindex(K.shape[:2]):
            ax.plot(time, K[j, i], label=f"{name}[{j},{i}]")
        ax.set_ylabel(name)
        ax.grid(True)
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize="small")
    axes[0].set_title("Adaptive gains")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig
