"""Realistic robot A: wheels, saturation, lag, slip and noise.

`RobotOptions` collects the non-ideal effects, each optional;
`realistic_robot` turns them into one block that replaces the kinematic
robot A of the tracking loop (same inputs ``u_a, r_a`` and outputs
``x_a, y_a, psi_a``, now the *measured* posture). The chain, from the
command to the measurement:

1. differential drive: the commanded (u_a, r_a) become wheel speeds,
   limited to ``|w| <= max_wheel_speed`` (`saturate_wheel_speeds`) and
   mapped back to body velocities (u_s, r_s);
2. first-order velocity lag, standing for the balancing robot's inner
   velocity loop: :math:`\\tau \\dot v = v_s - v`;
3. the ground: wheel slip, an unknown gain on the velocities (the
   ground sees :math:`(\\kappa_u u, \\kappa_r r)`), a wheel-radius error
   per wheel and a heading-rate bias, each piecewise constant in time
   (`mrac_control.twr.models.schedule`);
4. unicycle kinematics (paper eqs. 3-5) of the true posture;
5. additive measurement noise on the posture (`NoiseSignal`).

One fused block rather than five: inside `control.interconnect` every
chain of static blocks costs one more pass over all blocks per solver
step, and the fused block adds none.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np

from ...kernel.jit import jitable
from ..._memory import check_noise_grid
from ..._validation import (as_positive_scalar, as_vector,
                           check_system_keywords, ndim_of)
from ...kernel.kernel import Kernel, kernel_system
from ...kernel.layout import (Layout, array, code, flag, matrix, real, size,
                             vector)
from .kinematics import unicycle_rates
from .noise import INTERPOLATIONS, NoiseSignal, as_seed, noise_value
from .schedule import (SEGMENT, check_effect, check_schedule,
                       ground_velocities, schedule_table)
from .wheels import SATURATION_MODES, body_pair, wheel_pair, saturated_pair

__all__ = ["RobotOptions", "realistic_robot", "ROBOT_OUTPUTS",
           "robot_update", "robot_output", "ROBOT_LAYOUT", "ROBOT_PARAMS"]

#: Spacing (s) of the noise grid when `RobotOptions.noise_spacing` is None.
DEFAULT_NOISE_SPACING = 0.1
#: Outputs of `realistic_robot` besides the measured ``x_a, y_a, psi_a``.
ROBOT_OUTPUTS = ["x_a_true", "y_a_true", "psi_a_true", "u_a_true",
                 "r_a_true", "w_R", "w_L"]


def _pair(value, name):
    """A positive scalar or pair, returned as a 2-vector."""
    if ndim_of(value) == 0:
        return np.full(2, as_positive_scalar(value, name))
    vec = as_vector(value, name, 2)
    if np.any(vec <= 0):
        raise ValueError(f"{name}: entries must be > 0, got {vec.tolist()}")
    return vec


@dataclass(frozen=True)
class RobotOptions:
    """The non-ideal effects of robot A, each off by default.

    With every field at its default the robot is the paper's kinematic
    unicycle (the wheel mapping is then exactly undone). Every field is
    checked when the options are created: ``RobotOptions(wheel_radius=-1)``
    raises a `ValueError` naming ``wheel_radius``.

    Parameters
    ----------
    wheel_radius : float
        Wheel radius R (m), > 0. Default 0.1.
    track_width : float
        Distance b between the wheels (m), > 0. Default 0.4.
    max_wheel_speed : float or None
        Wheel-speed limit (rad/s), > 0; None (default) for no limit.
    saturation : {'clip', 'scale'}
        How the limit is enforced, see `saturate_wheel_speeds`.
        ``'scale'`` needs `max_wheel_speed` (without a limit it would be
        unused, so it is refused).
    time_constant : float, pair of float, or None
        Time constant tau (s) of the first-order velocity lag, > 0: one
        for both velocities or ``(tau_u, tau_r)``. None (default): no
        lag, the robot follows its commands at once (:doc:`/paper_reading`).
    slip : float or pair of float
        Gain on the velocities the ground sees, > 0: one for both, or
        ``(kappa_u, kappa_r)``; < 1 is slip. Default 1 (no slip). The
        controller does not know it.
    radius_error : float or pair of float
        True wheel radius over the nominal one, > 0: one for both wheels
        or ``(rho_R, rho_L)``. Default 1. Unequal radii make a straight
        command turn. The controller does not know it.
    heading_bias : float
        Heading-rate bias beta (rad/s) added to the true turn rate
        (e.g. a drifting gyro-based inner loop). Default 0.
    schedule : sequence of (float, dict)
        Changes of ``slip``, ``radius_error`` and ``heading_bias`` at
        given times (strictly increasing, > 0), each from its time on:
        ``((10.0, {'slip': 0.5}),)`` is a step to a wet floor at 10 s.
        Default () (constant). See `mrac_control.twr.models.schedule`.
    noise_std : float, sequence of 3 floats, or None
        Standard deviation of the measurement noise on (x, y, psi) in m,
        m, rad (a scalar: the same number for all three). None (default)
        for exact measurements.
    noise_spacing : float or None
        Grid spacing (s) of the noise samples, > 0. Default None:
        `DEFAULT_NOISE_SPACING`, 0.1 s (10 Hz, the rate of a GPS-like
        position fix). Only with `noise_std`: without noise there are no
        samples to space, so a spacing given alone is refused. A simulation refuses a
        grid whose samples (3 channels x horizon / noise_spacing, 8 bytes
        each) would take more than a quarter of the machine's memory,
        with a `mrac_control.MemoryBudgetError` naming ``noise_spacing``.
    noise_seed : int
        Seed of the noise, >= 0. Default 0.
    noise_interpolation : {'cubic', 'linear', 'hold'}
        See `NoiseSignal`. Default ``'cubic'``.
    initial_velocity : pair of float
        Velocity (u, r) of the lag at t = 0; default (0, 0), the robot at
        rest. Must respect the wheel-speed limit. A non-zero value needs
        `time_constant` (without a lag the robot has no velocity state:
        it moves at its first command, so the value would be unused, and
        it is refused).
    """

    wheel_radius: float = 0.1
    track_width: float = 0.4
    max_wheel_speed: object = None
    saturation: str = "clip"
    time_constant: object = None
    slip: object = 1.0
    radius_error: object = 1.0
    heading_bias: float = 0.0
    schedule: tuple = ()
    noise_std: object = None
    noise_spacing: object = None
    noise_seed: int = 0
    noise_interpolation: str = "cubic"
    initial_velocity: tuple = (0.0, 0.0)

    def __post_init__(self):
        self._checked_fields()

    def replace(self, **changes):
        """Return a copy with some fields changed (and checked).

        Parameters
        ----------
        **changes
            New values of fields, e.g. ``slip=0.5``.

        Returns
        -------
        RobotOptions
            The copy; an unknown field raises `TypeError`.
        """
        return dataclasses.replace(self, **changes)

    def check(self):
        """Validate every field; raise ValueError/TypeError naming it.

        The fields are already checked when the options are created;
        `check` returns the normalised copy.

        Returns
        -------
        RobotOptions
            A copy with numbers as floats and the pairs and triples as
            tuples of floats (one per channel).
        """
        return dataclasses.replace(self, **self._checked_fields())

    def _checked_fields(self):
        """Check every field; return the normalised ones by name."""
        R = as_positive_scalar(self.wheel_radius, "wheel_radius")
        b = as_positive_scalar(self.track_width, "track_width")
        limit = (None if self.max_wheel_speed is None else
                 as_positive_scalar(self.max_wheel_speed, "max_wheel_speed"))
        if (not isinstance(self.saturation, str)
                or self.saturation not in SATURATION_MODES):
            raise ValueError(f"saturation: expected one of "
                             f"{SATURATION_MODES}, got {self.saturation!r}")
        if limit is None and self.saturation != "clip":
            raise ValueError(f"saturation: {self.saturation!r} needs "
                             f"max_wheel_speed; without a wheel-speed limit "
                             f"there is nothing to {self.saturation}")
        tau = (None if self.time_constant is None
               else _pair(self.time_constant, "time_constant"))
        slip = _pair(self.slip, "slip")
        rho = check_effect("radius_error", self.radius_error, "radius_error")
        beta = check_effect("heading_bias", self.heading_bias, "heading_bias")
        schedule = check_schedule(self.schedule)
        std = None
        if self.noise_std is not None:
            std = (np.full(3, as_positive_scalar(self.noise_std, "noise_std",
                                                 allow_zero=True))
                   if ndim_of(self.noise_std) == 0
                   else as_vector(self.noise_std, "noise_std", 3))
            if np.any(std < 0):
                raise ValueError(f"noise_std: entries must be >= 0, got "
                                 f"{std.tolist()}")
        dt = (None if self.noise_spacing is None else
              as_positive_scalar(self.noise_spacing, "noise_spacing"))
        if dt is not None and std is None:
            raise ValueError(f"noise_spacing: {dt:g} s given without "
                             f"noise_std: there is no noise to sample, so "
                             f"it would be unused; give noise_std too (or "
                             f"leave noise_spacing at None)")
        seed = as_seed(self.noise_seed, "noise_seed")
        if (not isinstance(self.noise_interpolation, str)
                or self.noise_interpolation not in INTERPOLATIONS):
            raise ValueError(f"noise_interpolation: expected one of "
                             f"{INTERPOLATIONS}, got "
                             f"{self.noise_interpolation!r}")
        v0 = as_vector(self.initial_velocity, "initial_velocity", 2)
        if tau is None and np.any(v0 != 0):
            raise ValueError(f"initial_velocity: {tuple(v0.tolist())} is the "
                             f"initial state of the velocity lag and needs "
                             f"time_constant; without a lag the robot moves "
                             f"at its first command")
        if limit is not None:
            w0 = np.abs(wheel_pair(v0[0], v0[1], R, b))
            if max(w0) > limit:
                raise ValueError(f"initial_velocity: needs wheel speed "
                                 f"{max(w0):.4g} rad/s, above "
                                 f"max_wheel_speed {limit}")

        def as_tuple(vec):  # hashable and comparable, unlike arrays
            return None if vec is None else tuple(float(v) for v in vec)

        return dict(wheel_radius=R, track_width=b, max_wheel_speed=limit,
                    time_constant=as_tuple(tau), slip=as_tuple(slip),
                    radius_error=rho, heading_bias=beta, schedule=schedule,
                    noise_std=as_tuple(std), noise_spacing=dt, noise_seed=seed,
                    initial_velocity=as_tuple(v0))

    def noise(self):
        """Return the `NoiseSignal` of the measurement, or None.

        Returns
        -------
        NoiseSignal or None
            None when every standard deviation is 0 (or `noise_std` is
            None).
        """
        opts = self.check()
        if opts.noise_std is None or not any(s > 0 for s in opts.noise_std):
            return None
        return NoiseSignal(opts.noise_std, opts.spacing(), opts.noise_seed,
                           opts.noise_interpolation)

    def spacing(self):
        """Return the noise grid's spacing: `noise_spacing` or its default.

        Returns
        -------
        float
            `noise_spacing` (s), or `DEFAULT_NOISE_SPACING` when it is
            None.
        """
        return (DEFAULT_NOISE_SPACING if self.noise_spacing is None
                else float(self.noise_spacing))

    def initial_state(self, posture):
        """Return the initial state of `realistic_robot` at a posture.

        Parameters
        ----------
        posture : array_like, (3,)
            True initial posture (x, y, psi) of robot A.

        Returns
        -------
        ndarray
            The posture, followed by `initial_velocity` when there is a
            velocity lag.
        """
        opts = self.check()
        posture = as_vector(posture, "posture", 3)
        if opts.time_constant is None:
            return posture
        return np.concatenate([posture, opts.initial_velocity])


def realistic_robot(options=None, **kwargs):
    """Create robot A with wheels, limits, lag, slip and noise.

    .. math::

        \\omega_{R,L} &= \\mathrm{sat}\\big((u_a \\pm b r_a / 2) / R\\big),
        \\quad u_s = \\tfrac{R}{2}(\\omega_R + \\omega_L),
        \\quad r_s = \\tfrac{R}{b}(\\omega_R - \\omega_L) \\\\
        \\tau_u \\dot u_l &= u_s - u_l, \\qquad
        \\tau_r \\dot r_l = r_s - r_l \\\\
        \\dot x &= \\kappa_u u_l \\cos\\psi, \\quad
        \\dot y = \\kappa_u u_l \\sin\\psi, \\quad
        \\dot \\psi = \\kappa_r r_l \\\\
        (x_a, y_a, \\psi_a) &= (x, y, \\psi) + n(t)

    Without a lag :math:`(u_l, r_l) = (u_s, r_s)`; without a limit
    :math:`(u_s, r_s) = (u_a, r_a)`. The kinematics are the paper's
    eqs. 3-5 driven by the true velocities.
    A wheel-radius error and a heading-rate bias act between the lag
    and the kinematics, and slip, radius error and bias may change at
    the times of ``options.schedule`` (see `mrac_control.twr.models.schedule`).

    Parameters
    ----------
    options : RobotOptions, optional
        The effects; default `RobotOptions()` (the ideal robot).
    **kwargs
        Passed on to `control.nlsys`; default name ``'robot_a'``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u_a, r_a``; states ``x_a_true, y_a_true, psi_a_true``
        and, with a lag, ``u_a_lag, r_a_lag``; outputs ``x_a, y_a,
        psi_a`` (measured) followed by `ROBOT_OUTPUTS`: the true posture,
        the true velocities ``u_a_true, r_a_true`` (after lag and slip)
        and the wheel-speed commands ``w_R, w_L`` after saturation
        (rad/s). Its ``params`` are the fields of `options` in
        `ROBOT_PARAMS` (``slip``, ``noise_seed``, ...): change them with
        ``input_output_response(..., params=...)`` (a lag cannot be
        switched on or off that way: it adds states). Start it at
        ``options.initial_state(posture)``.

    Raises
    ------
    ValueError, TypeError
        If a field of `options` is invalid (the message names it).
    """
    check_system_keywords(kwargs, realistic_robot)
    if options is None:
        options = RobotOptions()
    if not isinstance(options, RobotOptions):
        raise TypeError(f"options: expected a RobotOptions, got "
                        f"{type(options).__name__}")
    opts = options.check()
    params = {key: getattr(opts, key) for key in ROBOT_PARAMS}
    lag = opts.time_constant is not None
    states = ["x_a_true", "y_a_true", "psi_a_true"]
    if lag:
        states += ["u_a_lag", "r_a_lag"]
    kwargs.setdefault("name", "robot_a")
    kwargs.setdefault("inputs", ["u_a", "r_a"])
    kwargs.setdefault("states", states)
    kwargs.setdefault("outputs", ["x_a", "y_a", "psi_a", *ROBOT_OUTPUTS])
    return kernel_system(_LAG_ROBOT if lag else _ROBOT, params, **kwargs)


#: Fields of `RobotOptions` that are parameters of `realistic_robot`.
ROBOT_PARAMS = ("wheel_radius", "track_width", "max_wheel_speed",
                "saturation", "time_constant", "slip", "radius_error",
                "heading_bias", "schedule", "noise_std", "noise_spacing",
                "noise_seed", "noise_interpolation")

#: The robot's parameter vector: R, b, the wheel-speed limit (0: none)
#: and how it is enforced; whether there is a lag and its rates 1/tau;
#: whether there is noise, its grid spacing and interpolation, and its
#: samples (3 channels x ``samples``, each covering [0, horizon]: the
#: horizon sizes the table when the vector is packed); the ground's
#: segment table (`mrac_control.twr.models.schedule.schedule_table`). The
#: tables' lengths vary by run, so they are not part of the structure.
ROBOT_LAYOUT = Layout(
    "robot", real("wheel_radius"), real("track_width"),
    real("max_wheel_speed"),
    code("saturation", {mode: k for k, mode in enumerate(SATURATION_MODES)}),
    flag("lag"), real("lag_rate_u"), real("lag_rate_r"),
    flag("noise"), real("noise_spacing"),
    code("noise_interpolation",
         {mode: k for k, mode in enumerate(INTERPOLATIONS)}),
    size("samples", static=False), array("noise_table", 3, "samples"),
    size("segments", static=False), array("ground", "segments", SEGMENT))
_L = ROBOT_LAYOUT.slots
_static = ROBOT_LAYOUT.static


def _robot_values(params, horizon):
    """Return the `ROBOT_LAYOUT` values of `params` for a horizon."""
    # params={'noise_std': None} turns a noisy robot's noise off: its
    # spacing then has no samples to space
    quiet = params.get("noise_std") is None
    opts = RobotOptions(**{key: params[key] for key in ROBOT_PARAMS
                           if key in params and not (
                               quiet and key == "noise_spacing")}).check()
    lag = opts.time_constant
    noise = opts.noise()
    if noise is not None:
        # refused before the samples are drawn; a simulation holds up to
        # three grids at once: the samples, this vector and the vector of
        # the block's other function (update or output)
        check_noise_grid(float(horizon), noise.spacing, noise.size, None,
                         "noise_spacing", copies=3)
    rate_u, rate_r = (0.0, 0.0) if lag is None else (1.0 / tau for tau in lag)
    return dict(
        wheel_radius=opts.wheel_radius, track_width=opts.track_width,
        max_wheel_speed=(0.0 if opts.max_wheel_speed is None
                         else opts.max_wheel_speed),
        saturation=opts.saturation, lag=lag is not None,
        lag_rate_u=rate_u, lag_rate_r=rate_r, noise=noise is not None,
        noise_spacing=opts.spacing(),
        noise_interpolation=opts.noise_interpolation,
        noise_table=(np.zeros((3, 0)) if noise is None
                     else noise.table(horizon)),
        ground=schedule_table(opts.slip, opts.radius_error,
                              opts.heading_bias, opts.schedule))


@jitable
def _ground(theta):
    """Return the ground's segment table in theta."""
    return matrix(theta, _L.ground, int(theta[_L.segments]), SEGMENT)


@jitable
def _body_velocities(u, theta):
    """Return (w_R, w_L, u_s, r_s): saturated wheels and body speeds."""
    R = theta[_L.wheel_radius]
    b = theta[_L.track_width]
    w_R, w_L = wheel_pair(u[0], u[1], R, b)
    limit = theta[_L.max_wheel_speed]
    if limit > 0.0:
        w_R, w_L = saturated_pair(w_R, w_L, limit,
                                  _static(theta, _L.saturation))
        u_s, r_s = body_pair(w_R, w_L, R, b)
        return w_R, w_L, u_s, r_s
    return w_R, w_L, u[0], u[1]


@jitable
def _true_velocities(t, x, theta, u_s, r_s):
    """Return what the ground sees of the lag's state, or of (u_s, r_s)."""
    if _static(theta, _L.lag):
        u_s = x[3]
        r_s = x[4]
    return ground_velocities(t, u_s, r_s, _ground(theta),
                             theta[_L.wheel_radius], theta[_L.track_width])


@jitable
def robot_update(t, x, u, theta, dx):
    """Write the derivative of the true posture (and lagged speeds)."""
    w_R, w_L, u_s, r_s = _body_velocities(u, theta)
    if _static(theta, _L.lag):
        dx[3] = theta[_L.lag_rate_u] * (u_s - x[3])
        dx[4] = theta[_L.lag_rate_r] * (r_s - x[4])
    u_t, r_t = _true_velocities(t, x, theta, u_s, r_s)
    unicycle_rates(u_t, r_t, x[2], dx)


@jitable
def robot_output(t, x, u, theta, y):
    """Write the measured posture, then `ROBOT_OUTPUTS`."""
    w_R, w_L, u_s, r_s = _body_velocities(u, theta)
    for i in range(3):
        y[i] = x[i]
        y[3 + i] = x[i]
    if _static(theta, _L.noise):
        count = int(theta[_L.samples])
        samples = vector(theta, _L.noise_table, 3 * count)
        for i in range(3):
            y[i] += noise_value(t, samples, i * count, theta[_L.noise_spacing],
                                _static(theta, _L.noise_interpolation))
    y[6], y[7] = _true_velocities(t, x, theta, u_s, r_s)
    y[8] = w_R
    y[9] = w_L


#: Without a lag the true velocities and the wheel speeds read the
#: command; the postures never do.
_ROBOT = Kernel(robot_update, robot_output,
                ROBOT_LAYOUT.packing(_robot_values), feedthrough=(6, 7, 8, 9))
#: With a lag only the wheel speeds read the command.
_LAG_ROBOT = Kernel(robot_update, robot_output,
                    ROBOT_LAYOUT.packing(_robot_values), feedthrough=(8, 9))
