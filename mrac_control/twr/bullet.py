"""A physics-engine robot: Clearpath's Husky in Bullet.

A robot the package did not write: `pybullet_data`'s Husky (a four-wheel
skid-steer robot of about 50 kg), simulated by Bullet headless, driven by
any `TrackingController` at a sample time `sample_time`. At each sample the
controller reads the measured posture (Bullet's base position and yaw)
and the reference of a `Trajectory`; its commands are clipped to the
robot's limits, turned into wheel speeds from the nominal geometry,
:math:`\\omega_{R,L} = (u \\pm b r / 2) / R`, and held for the sample
by the wheel motors (Bullet's velocity control, with a torque limit)
over several physics steps. The result is a `control.TimeResponseData`
with the signals of `mrac_control.twr.simulate`, so
`mrac_control.twr.metrics.tracking_metrics` and the plots read it.

The Husky is one robot of `mrac_control.twr.physics` (its
`~mrac_control.twr.physics.husky`), and `simulate_bullet` is
`~mrac_control.twr.physics.simulate_physics` on it with the options of
`HuskyOptions`: the same numbers, bit for bit. Needs the optional extra
``bullet`` (``pip install "mrac_control[bullet]"``); `mrac_control.twr`
does not import this module.
"""

from .models.bullet_world import (HuskyGeometry, HuskyOptions,
                                  as_husky_options, husky_geometry,
                                  husky_geometry_of, husky_physics_options,
                                  husky_robot)
from .physics.recorder import DEMAND_BOUND, PHYSICS_OUTPUTS
from .physics.run import HeldCommand, _simulate  # noqa: F401 (its old home)

__all__ = ["simulate_bullet", "husky_geometry", "HuskyOptions",
           "HuskyGeometry", "BULLET_OUTPUTS", "DEMAND_BOUND"]

#: Outputs after `TRACKING_OUTPUTS` and `CONTROL_OUTPUTS`: true posture
#: (heading continuous), measured body velocities, the applied (clipped)
#: commands, the wheel-speed commands and the measured wheel speeds, the
#: body's tilt from upright (rad), whether it flipped (0 or 1, kept),
#: and the outer controller's demand before any clipping or inner loop
#: (`mrac_control.twr.physics.run.PHYSICS_OUTPUTS`).
BULLET_OUTPUTS = PHYSICS_OUTPUTS


def simulate_bullet(controller, trajectory, horizon=None, *, sample_time=None,
                    robot=None,
                    offset=(0.0, 0.0, 0.0), seed=0, discretization=None,
                    inner_loop=None, design_limits=None):
    """Simulate the Bullet Husky tracking a trajectory, sampled.

    Robot A is the Husky, started at the trajectory's initial posture
    plus `offset` and left to settle on the ground for 0.25 s; the
    reference robot B follows the trajectory. At each sample
    :math:`t_k = k T_s`, k = 0, ..., N - 1, the controller reads the
    measured posture and the reference :math:`(x_b, y_b, \\psi_b, u_b,
    r_b)(t_k)` and returns :math:`(u_a, r_a)`; these are clipped to
    ``|u| <= robot.max_speed``, ``|r| <= robot.max_turn_rate``, turned
    into wheel speeds

    .. math::

        \\omega_{R,L} = \\frac{u \\pm b r / 2}{R}

    with the R and b read from the URDF, and held over the sample
    (``ceil(sample_time / robot.time_step)`` equal physics steps). One Bullet
    client per call, connected and disconnected here.

    Parameters
    ----------
    controller : str or TrackingController
        A key of `CONTROLLERS` (the sampled controller of the
        trajectory's scenario is built, see `trajectory_scenario`, with
        the robot's limits and `inner_loop`), or an object with
        ``step(t, measured_posture, reference)`` returning ``(u_a,
        r_a)``, stepped from its current state; a `TrackingController`
        with an inner loop is also given the measured body velocities
        (``measured_velocity``).
    trajectory : Trajectory
        The reference, e.g. ``circle(radius=4, speed=0.8)``.
    horizon : float, optional
        Horizon (s), >= `sample_time`; default the trajectory's
        duration. The samples run to the last multiple of `sample_time`
        not beyond `horizon`.
    sample_time : float, optional
        Sample time (s), > 0. Default the controller's ``sample_time``,
        else 0.02.
    robot : HuskyOptions, optional
        Limits, motor force, friction, noise. Default ``HuskyOptions()``.
    offset : sequence of 3 floats, optional
        Start offset of robot A from the trajectory's start (m, m, rad).
    seed : int, optional
        Seed (>= 0) of the measurement noise (`numpy.random.default_rng`).
        Bullet itself is deterministic: equal arguments give equal
        results, bit for bit.
    discretization : str, optional
        Rule of the sampled law of a named controller (default
        ``'euler'``).
    inner_loop : None, {'pi', 'adaptive'} or InnerLoop, optional
        An inner velocity loop for a named controller, closed on the
        Husky's measured body velocities (see
        `mrac_control.twr.control.inner_loop`). Default None.
    design_limits : None, bool or CommandLimits, optional
        The limits a named controller is built for: None (default) or
        True, the robot's (`CommandLimits` of ``robot.max_speed``,
        ``robot.max_turn_rate`` in its scenario, see
        `mrac_control.twr.models.limits`); a `CommandLimits` (e.g. with
        ``shield=True``); False, none (the commands are clipped at the
        robot all the same). Only for a named controller.

    Returns
    -------
    SimulationResponse
        At the samples: outputs `TRACKING_OUTPUTS` (``x_a, y_a, psi_a``
        the posture the controller read; ``x_e, y_e, psi_e`` the true
        error, heading continuous), `CONTROL_OUTPUTS` (``u_a, r_a`` the
        controller's commands, held from :math:`t_k`; the last sample
        repeats the one before) and `BULLET_OUTPUTS`; inputs ``u_b,
        r_b``; states the controller's, by block (``mrac_K1[0,0]``, ...)
        when it has `TrackingController.description`. ``engine`` is
        ``'bullet'``, ``scenario`` the run's scenario, ``divergence``
        the `mrac_control.DivergenceError` of a non-finite command
        (``reason='nonfinite'``, signal ``u_a`` or ``r_a``) or a demand
        beyond `DEMAND_BOUND` times the limits (``reason='bound'``,
        signal ``u_demand`` or ``r_demand``), which stopped the run
        there (the response ends at that sample), else None. Its
        ``info`` also holds ``flipped`` (bool), ``flip_time`` (s or
        None), ``controller``, ``geometry`` (`HuskyGeometry`),
        ``robot`` and ``trajectory``.

    Raises
    ------
    ValueError, TypeError
        For a bad controller, trajectory, horizon, sample_time or option, or a
        trajectory whose speed or turn rate is beyond the robot's
        limits; the message names the argument.

    Examples
    --------
    >>> from mrac_control import twr
    >>> from mrac_control.twr.bullet import simulate_bullet
    >>> run = simulate_bullet("kanayama", twr.circle(radius=4, speed=0.8),
    ...                       horizon=2.0)
    >>> run.info["flipped"]
    False
    """
    robot = as_husky_options(robot)
    return _simulate(controller, trajectory, horizon, husky_robot(robot),
                     "bullet", sample_time, offset, seed,
                     husky_physics_options(robot), discretization,
                     inner_loop, design_limits,
                     info=lambda world: {"geometry": husky_geometry_of(world),
                                         "robot": robot})
