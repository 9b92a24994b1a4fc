"""Access to named signals of a tracking response."""

import numpy as np

from ..models.posture import wrap_angle

__all__ = ["signal", "position_error", "heading_error"]


def signal(response, label):
    """Return one named output (or state) of a response as a 1D array.

    Parameters
    ----------
    response : control.TimeResponseData
        A simulation response.
    label : str
        An output label, or else a state label.

    Returns
    -------
    ndarray
        The signal at the response's times.

    Raises
    ------
    ValueError
        If the response has no signal of that name.
    """
    for kind in ("outputs", "states"):
        labels = getattr(response, f"{kind[:-1]}_labels", None) or []
        if label in labels:
            return np.asarray(getattr(response, kind)[label])
    raise ValueError(f"response: has no output or state named {label!r}")


def position_error(response):
    """Return the distance of robots A and B, sqrt(x_e^2 + y_e^2).

    Parameters
    ----------
    response : control.TimeResponseData
        A tracking response (outputs ``x_e``, ``y_e``).

    Returns
    -------
    ndarray
        The measured position error (m) at the response's times.
    """
    return np.hypot(signal(response, "x_e"), signal(response, "y_e"))


def heading_error(response):
    """Return psi_e wrapped to (-pi, pi].

    Parameters
    ----------
    response : control.TimeResponseData
        A tracking response (output ``psi_e``).

    Returns
    -------
    ndarray
        The heading error (rad) at the response's times.
    """
    return wrap_angle(signal(response, "psi_e"))
