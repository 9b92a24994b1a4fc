"""Figures of a tracking response (paper Figs. 3 and 4, and the gains).

Every function returns the `matplotlib.figure.Figure`; none calls
``plt.show()``.
"""

import re

import matplotlib.pyplot as plt
import numpy as np

from ...blocks.gains import gain_trajectories
from ..metrics.signals import signal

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


def plot_paths(response, ax=None, labels=("TWR A", "TWR B (reference)"),
               title="Trajectories of TWR A and TWR B"):
    """Draw the x-y paths of robots A and B (paper Fig. 3).

    Parameters
    ----------
    response : control.TimeResponseData
        Response with outputs ``x_a, y_a, x_b, y_b``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure when omitted.
    labels : tuple of 2 str, optional
        Legend entries of A and B.
    title : str, optional
        Title of the axes.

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
    ax.set_title(title)
    return fig


def plot_postures(response, fig=None,
                  title="Posture of TWR A and TWR B"):
    """Draw x, y, psi of robots A and B against time (paper Fig. 4).

    Parameters
    ----------
    response : control.TimeResponseData
        Response with outputs ``x_a, y_a, psi_a, x_b, y_b, psi_b``.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared); a new one when omitted.
    title : str, optional
        Title of the top axes.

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
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    return fig


#: Note drawn on the K2 panel of `plot_gains` when r is identically 0.
K2_ZERO_REFERENCE_NOTE = "r = 0: K2 does not adapt"
#: Note drawn on the K2 panel when K2 is constant for another reason.
K2_CONSTANT_NOTE = "K2 constant: it does not adapt"


def _reference_is_zero(response):
    """True if the response has inputs ``r[k]`` and all are 0; else False."""
    labels = list(response.input_labels or [])
    rows = [i for i, label in enumerate(labels)
            if re.fullmatch(r"r\[\d+\]", label)]
    inputs = np.asarray(response.inputs).reshape(len(labels), -1)
    return bool(rows) and not np.any(inputs[rows])


def _k2_note(response, K2):
    """Return the note of the K2 panel of `plot_gains`, or None.

    Parameters
    ----------
    response : control.TimeResponseData
        The response the gains come from.
    K2 : ndarray, (m, p, len(time))
        K2(t), from `mrac_control.blocks.gains.gain_trajectories`.

    Returns
    -------
    str or None
        `K2_ZERO_REFERENCE_NOTE` if the response's reference inputs
        ``r[k]`` are identically 0 (K2' is proportional to r, so K2
        keeps its initial value), `K2_CONSTANT_NOTE` if K2 is constant
        otherwise, None when K2 moves.
    """
    if _reference_is_zero(response):
        return K2_ZERO_REFERENCE_NOTE
    if K2.size and np.all(K2 == K2[..., :1]):
        return K2_CONSTANT_NOTE
    return None


def plot_gains(response, law=None, fig=None, title="Adaptive gains"):
    """Draw the adaptive gains K1 and K2 against time.

    The K2 panel is always drawn, so the figure always has two axes.
    When the response's reference inputs ``r[k]`` are identically 0 (the
    paper's scenario), K2' = -(B'B)^-1 B'P e r' is 0 and the panel's
    lines are flat at K2(0): the panel says so in a text box,
    "r = 0: K2 does not adapt" ("K2 constant: it does not adapt" when
    K2 is constant for another reason).

    Parameters
    ----------
    response : control.TimeResponseData
        Response whose states include the gains.
    law : str, optional
        Name of the law block if the response holds several.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it is cleared).
    title : str, optional
        Title of the top axes.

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
    note = _k2_note(response, K2)
    if note is not None:
        axes[1].text(0.5, 0.5, note, transform=axes[1].transAxes,
                     ha="center", va="center",
                     bbox={"boxstyle": "round", "facecolor": "white",
                           "alpha": 0.9})
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig
