"""Short summary of a tracking response, as printed by the CLI."""

import numpy as np

from ...blocks.gains import gain_trajectories
from .tracking import settling_time
from .signals import heading_error, position_error

__all__ = ["tracking_summary"]


def tracking_summary(response, band=0.05):
    """Summarise a tracking response in plain Python types.

    Parameters
    ----------
    response : control.TimeResponseData
        A response of `mrac_control.twr.simulate`.
    band : float, optional
        Position-error band of the settling time (default 0.05 m).

    Returns
    -------
    dict
        ``final_position_error`` (m), ``final_heading_error`` (rad,
        wrapped), ``settling_time`` (s after which the position error
        stays under `band`, or None if it never does), ``band``,
        ``horizon``, and, when the response has gains, ``K1`` and ``K2``
        at the final time as nested lists.
    """
    pos = position_error(response)
    head = heading_error(response)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(head))):
        raise ValueError("response: the posture error is not finite "
                         "(did the simulation diverge?)")
    time = np.asarray(response.time)
    summary = {
        "horizon": float(time[-1]),
        "final_position_error": float(pos[-1]),
        "final_heading_error": float(head[-1]),
        "band": float(band),
        "settling_time": settling_time(time, pos, band),
    }
    try:
        K1, K2 = gain_trajectories(response)
    except ValueError:
        return summary
    summary["K1"] = K1[:, :, -1].tolist()
    summary["K2"] = K2[:, :, -1].tolist()
    return summary
