"""Short summary of a tracking response, as printed by the CLI."""

import numpy as np

from ...blocks.gains import gain_trajectories, response_gain_blocks
from .tracking import settling_time
from .signals import heading_error, position_error

__all__ = ["tracking_summary"]

#: The block of robot A in a tracking loop: the gains of blocks inside
#: it (a dynamic robot's adaptive inner loop) are not the controller's.
_ROBOT_A = "robot_a_"


def _controller_gains(response):
    """K1, K2 of the controller's law, or None (robot A's excluded)."""
    laws = [block for block, matrices in response_gain_blocks(response).items()
            if "K1" in matrices and "K2" in matrices
            and not str(block).startswith(_ROBOT_A)]
    if len(laws) != 1:
        return None
    return gain_trajectories(response, law=laws[0])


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
        ``horizon``, and, when the controller has adaptive gains, ``K1``
        and ``K2`` at the final time as nested lists: the states its law
        declares (see `mrac_control.gain_trajectories`). The gains of a
        block inside robot A (the adaptive inner loop of a
        `DynamicRobot`) are not the controller's and are not reported.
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
    gains = _controller_gains(response)
    if gains is None:
        return summary
    K1, K2 = gains
    summary["K1"] = K1[:, :, -1].tolist()
    summary["K2"] = K2[:, :, -1].tolist()
    return summary
