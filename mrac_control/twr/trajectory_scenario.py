"""A tracking scenario whose reference robot follows a trajectory."""

import dataclasses

import numpy as np

from .._validation import as_positive_scalar, as_vector
from .models.posture import body_frame_error, wrapped
from .scenario import Scenario
from .trajectories import Trajectory

__all__ = ["trajectory_scenario"]


def trajectory_scenario(trajectory, *, offset=(0.0, 0.0, 0.0), horizon=None,
                        robot=None, name=None, **fields):
    """Return a Scenario in which robot B follows an earth-fixed path.

    Robot B starts on the path, :math:`\\xi_b(0) = (x(0), y(0),
    \\psi(0))`, and is driven by the flat inputs :math:`u_b(t), r_b(t)`
    of the trajectory (`mrac_control.twr.trajectories`); robot A starts
    at :math:`\\xi_a(0) = \\xi_b(0) + \\delta`.

    The reference model starts at the initial posture error,
    :math:`x_m(0) = x(0)` (heading wrapped), so the MRAC error
    :math:`e = x - x_m` starts at zero and the laws adapt only to what
    the model does not predict. The paper's scenario starts the model at
    zero: the law then begins with an error as large as the offset,
    which a robot at its speed or turn-rate limit cannot remove as fast
    as the model asks, and its gains grow from that error alone (on the
    shipped caster robot, ``'mrac_matched_bias'`` from 1 m off diverged
    in 15 of its 42 physics runs that way, and in 1 from the error's
    start). Give ``xm0`` to choose another start.

    Parameters
    ----------
    trajectory : Trajectory
        E.g. `figure_eight()` or `waypoint_path(points)`.
    offset : sequence of 3 floats, optional
        Start offset delta = (dx, dy, dpsi) of robot A from robot B in
        earth-fixed coordinates (m, m, rad). Default zero.
    horizon : float, optional
        Horizon (s); default the trajectory's duration (one period of a
        periodic one). An open path (e.g. waypoints) cannot be simulated
        beyond its end: `Scenario.velocities` then raises.
    robot : RobotOptions, optional
        Non-ideal robot A, see `realistic_robot`.
    name : str, optional
        Default the trajectory's name.
    **fields
        Further `Scenario` fields (Am, Q, K1_0, output_spacing,
        description, ...); the defaults are those of `Scenario` (the
        paper's Am, Bm, Q and initial gains).

    Returns
    -------
    Scenario
        Checked; ``u_b`` and ``r_b`` are the trajectory's callables.
    """
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory: expected a Trajectory, got "
                        f"{type(trajectory).__name__}")
    delta = as_vector(offset, "offset", 3)
    horizon = (trajectory.duration if horizon is None
               else as_positive_scalar(horizon, "horizon"))
    if not trajectory.periodic and horizon > trajectory.duration * (1 + 1e-9):
        raise ValueError(f"horizon: the trajectory ends at "
                         f"{trajectory.duration:.6g} s, got {horizon}")
    known = {f.name for f in dataclasses.fields(Scenario)}
    for key in fields:
        if key not in known:
            raise TypeError(f"{key}: not a Scenario field; fields are "
                            f"{sorted(known)}")
    for key in ("posture_a", "posture_b", "u_b", "r_b"):
        if key in fields:
            raise TypeError(f"{key}: set by the trajectory; use offset to "
                            f"place robot A")
    posture_b = np.array(trajectory.initial_posture())
    fields.setdefault("description", f"robot B on {trajectory!r}")
    if "xm0" not in fields:
        error = body_frame_error(posture_b + delta, posture_b)
        fields["xm0"] = np.array([error[0], error[1], wrapped(error[2])])
    scenario = Scenario(name=trajectory.name if name is None else name,
                        posture_a=tuple(posture_b + delta),
                        posture_b=tuple(posture_b),
                        u_b=trajectory.u_b, r_b=trajectory.r_b,
                        horizon=horizon, robot=robot, **fields)
    return scenario.check()
