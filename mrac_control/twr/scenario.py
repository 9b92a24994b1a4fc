"""Simulation scenarios of the tracking problem (paper Sec. 4)."""

import dataclasses
import inspect
import numbers
from dataclasses import dataclass, field
from typing import Callable, Union

import numpy as np

from .._validation import (as_learning_rate, as_matrix, as_positive_scalar,
                           as_vector, lookup)
from ..blocks.law import adaptive_law
from ..blocks.modifications import REMOVED_KEYWORDS, as_modification
from ..blocks.refmodel import lyapunov_matrix
from .models.posture import body_frame_error
from .models.cascade import DynamicRobot
from .control.inner_loop import as_inner_loop
from .models.limits import as_limits
from .models.robot import RobotOptions

__all__ = ["Scenario", "paper_scenario", "check_law_options",
           "scenario_fields", "FIELD_ROLES", "SCENARIO_LAW_FIELDS"]

#: The roles a `Scenario` field can play, each declared once in the
#: field's metadata (``roles``) and read by `scenario_fields`.
FIELD_ROLES = {
    "law": "a keyword of adaptive_law the scenario sets from its own field",
    "per_run": "does not change a run's loop: the batch runs share one",
    "sweep": "a sweep can set it whole (a key of SWEEP_PARAMETERS)",
}


def _field(default=dataclasses.MISSING, *, factory=dataclasses.MISSING,
           roles=()):
    """A dataclass field whose metadata declares its `FIELD_ROLES`."""
    unknown = set(roles) - set(FIELD_ROLES)
    if unknown:
        raise ValueError(f"roles: unknown {sorted(unknown)}; roles are "
                         f"{sorted(FIELD_ROLES)}")
    return field(default=default, default_factory=factory,
                 metadata={"roles": frozenset(roles)})


def check_law_options(options, name="law_options"):
    """Validate extra keywords of `adaptive_law` (a modification).

    Parameters
    ----------
    options : dict or None
        Keyword arguments such as ``{'modification':
        mc.sigma_modification(0.1)}``.
    name : str, optional
        Name of the argument, for messages.

    Returns
    -------
    dict
        A copy of the options (empty for None).

    Raises
    ------
    TypeError
        If `options` is not a dict with string keys, the modification
        is not None or a `Modification` object, or a key is a
        modification parameter the law no longer takes (``sigma``,
        ``bound``, ``epsilon``, ``width``).
    ValueError
        If a key is not a keyword-only parameter of `adaptive_law`, or
        is one the caller sets itself (initial gains, learning rates).
    """
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"{name}: expected a dict of adaptive_law keywords, "
                        f"got {type(options).__name__}")
    allowed = [key for key, arg in
               inspect.signature(adaptive_law).parameters.items()
               if arg.kind is inspect.Parameter.KEYWORD_ONLY
               and key not in SCENARIO_LAW_FIELDS]
    for key in options:
        if key in REMOVED_KEYWORDS:
            raise TypeError(f"{name}: {key!r} is not a keyword of "
                            f"adaptive_law; a modification is one object, "
                            f"pass {REMOVED_KEYWORDS[key]} (the key "
                            f"'modification')")
        if key in SCENARIO_LAW_FIELDS:
            raise ValueError(f"{name}: {key!r} is set by its own field, not "
                             f"here")
        if key in ("dt", "discretization"):
            raise ValueError(f"{name}: {key!r} is not a law option; run the "
                             f"law digitally with simulate(..., sample_time"
                             f"=..., discretization=...)")
        if key == "adapt_input":
            # an input nothing would drive: the law would not adapt
            raise ValueError(f"{name}: 'adapt_input' is set by the "
                             f"scenario's limits, which also drive it: use "
                             f"limits=CommandLimits(..., hold_gains=True or "
                             f"'outward')")
        if key not in allowed:
            raise ValueError(f"{name}: unknown option {key!r}; options are "
                             f"{allowed}")
    as_modification(options.get("modification"), f"{name}['modification']")
    return dict(options)

#: Most output time points horizon / output_spacing of a scenario (see
#: `twr.simulate`).
MAX_OUTPUT_POINTS = 10_000_000

Velocity = Union[float, Callable[[np.ndarray], np.ndarray]]


@dataclass
class Scenario:
    """The set-up of one tracking simulation.

    A plain, mutable record: change a field, or use `replace` for a
    modified copy. Every field is checked when the scenario is created
    (and by `replace`, which creates one): a bad value raises a
    `ValueError`/`TypeError` naming the field at once. A field changed
    by assignment afterwards is checked by `check` (which `simulate`
    calls). Angles are in radians, lengths in metres, time in
    seconds. Each field declares in its metadata the roles it plays
    (`FIELD_ROLES`; `scenario_fields` lists the fields of a role).

    Parameters
    ----------
    name : str
        Short name used in tables and plots.
    posture_a : tuple of 3 floats
        Initial posture (x, y, psi) of the controlled robot A.
    posture_b : tuple of 3 floats
        Initial posture of the reference robot B.
    u_b, r_b : float or callable
        Linear and angular velocity of robot B: a constant, or a function
        of a time array returning an array of the same shape.
    Am, Bm : ndarray
        Reference model (eq. 21); Am must be Hurwitz.
    Q : ndarray
        SPD weight of the Lyapunov equation (eq. 32).
    K1_0, K2_0 : ndarray
        Initial gains, 2x3 and 2xp.
    xm0 : ndarray
        Initial state of the reference model.
    r : ndarray
        Constant reference input of the reference model (p entries).
    gamma_x, gamma_r : float, ndarray or None
        Learning rates; None is the identity (the paper's law).
    law_options : dict
        Further keywords of `mrac_control.adaptive_law`, e.g. a robust
        modification: ``{'modification': mc.sigma_modification(0.1)}``.
        Empty (default): the paper's law.
    horizon : float
        Length of the simulated time (s).
    output_spacing : float
        Spacing of the output time points (s).
    description : str
        One line for humans.
    robot : RobotOptions, DynamicRobot or None
        Non-ideal effects of robot A (wheel-speed limit, velocity lag,
        slip, measurement noise), see `mrac_control.twr.RobotOptions`,
        or a torque-driven robot A with an inner velocity loop, see
        `mrac_control.twr.DynamicRobot`; None (default) is the paper's
        kinematic robot.
    limits : CommandLimits or None
        Bounds on robot A's commands (forward speed, turn rate), a
        design input of every controller (see
        `mrac_control.twr.models.limits`): commands clipped, integrators and
        adaptive gains kept from winding up. None (default): no limits.
    inner_loop : None, {'pi', 'adaptive'} or InnerLoop
        An inner velocity loop on robot A's measured velocities under
        every controller (see `mrac_control.twr.control.inner_loop`); needs a
        robot A that outputs them (a realistic robot with a velocity
        lag, or a `DynamicRobot`). None (default): none.
    """

    name: str = _field("scenario", roles=["per_run"])
    posture_a: tuple = _field((0.0, 0.0, 0.0), roles=["per_run", "sweep"])
    posture_b: tuple = _field((0.0, 0.0, 0.0), roles=["per_run", "sweep"])
    u_b: Velocity = _field(1.0, roles=["sweep"])
    r_b: Velocity = _field(0.0, roles=["sweep"])
    Am: np.ndarray = _field(factory=lambda: np.diag([-10.0, -2.0, -50.0]),
                            roles=["sweep"])
    Bm: np.ndarray = _field(factory=lambda: np.eye(3), roles=["sweep"])
    Q: np.ndarray = _field(factory=lambda: np.diag([100.0, 10.0, 10.0]),
                           roles=["sweep"])
    K1_0: np.ndarray = _field(factory=lambda: np.eye(2, 3),
                              roles=["law", "per_run", "sweep"])
    K2_0: np.ndarray = _field(factory=lambda: np.eye(2, 3),
                              roles=["law", "per_run", "sweep"])
    xm0: np.ndarray = _field(factory=lambda: np.zeros(3),
                             roles=["per_run", "sweep"])
    r: np.ndarray = _field(factory=lambda: np.zeros(3),
                           roles=["per_run", "sweep"])
    gamma_x: object = _field(None, roles=["law", "sweep"])
    gamma_r: object = _field(None, roles=["law", "sweep"])
    law_options: dict = field(default_factory=dict)
    horizon: float = _field(30.0, roles=["per_run"])
    output_spacing: float = _field(0.01, roles=["per_run"])
    description: str = _field("", roles=["per_run"])
    robot: object = None
    limits: object = None
    inner_loop: object = None

    def __post_init__(self):
        self._checked_fields()

    def replace(self, **changes):
        """Return a copy with some fields changed (and checked).

        Parameters
        ----------
        **changes
            New values of fields, e.g. ``horizon=10.0``.

        Returns
        -------
        Scenario
            The copy; an unknown field raises `TypeError`.
        """
        return dataclasses.replace(self, **changes)

    def velocities(self, t):
        """Return (u_b(t), r_b(t)) as arrays shaped like `t`.

        Parameters
        ----------
        t : float or array_like
            Times (s).

        Returns
        -------
        u_b : ndarray
            Robot B's linear velocity at `t`.
        r_b : ndarray
            Robot B's angular velocity at `t`.
        """
        t = np.asarray(t, dtype=float)
        out = []
        for label in ("u_b", "r_b"):
            value = getattr(self, label)
            v = value(t) if callable(value) else np.full(t.shape, float(value))
            try:
                v = np.broadcast_to(np.asarray(v, dtype=float), t.shape)
            except (TypeError, ValueError):
                raise ValueError(f"{label}: must return numbers shaped like "
                                 f"its time argument {t.shape}, got "
                                 f"{np.shape(v)}") from None
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{label}: is not finite on the time grid")
            out.append(np.array(v))
        return out[0], out[1]

    def operating_point(self):
        """Return (u_b, r_a) at t = 0, where r_a = r_b on the trajectory.

        Returns
        -------
        u_b : float
            Robot B's linear velocity at t = 0.
        r_a : float
            Robot A's angular velocity at the operating point of the
            linearised plant (eq. 19).
        """
        u_b, r_b = self.velocities(np.zeros(1))
        return float(u_b[0]), float(r_b[0])

    def initial_error(self):
        """Return the initial posture error (eq. 13).

        Returns
        -------
        ndarray, (3,)
            (x_e, y_e, psi_e) at t = 0.
        """
        return body_frame_error(self.posture_a, self.posture_b)

    def lyapunov_matrix(self):
        """Return P solving Am^T P + P Am = -Q.

        Returns
        -------
        ndarray, (3, 3)
            See `mrac_control.lyapunov_matrix`.
        """
        return lyapunov_matrix(self.Am, self.Q)

    def check(self):
        """Validate every field; raise ValueError/TypeError naming it.

        Returns
        -------
        Scenario
            A copy whose matrix fields are float arrays.
        """
        return dataclasses.replace(self, **self._checked_fields())

    def _checked_fields(self):
        """Check every field; return the normalised ones by name."""
        if not isinstance(self.name, str):
            raise TypeError(f"name: expected a str, got "
                            f"{type(self.name).__name__}")
        Am = as_matrix(self.Am, "Am", (3, 3))
        Bm = as_matrix(self.Bm, "Bm", (3, None))
        p = Bm.shape[1]
        Q = as_matrix(self.Q, "Q", (3, 3))
        lyapunov_matrix(Am, Q)  # Hurwitz and SPD checks
        for label in ("u_b", "r_b"):
            value = getattr(self, label)
            if not callable(value):
                if isinstance(value, bool) or not isinstance(value, numbers.Real):
                    raise TypeError(f"{label}: expected a number or a "
                                    f"function of time, got {value!r}")
        self.velocities(np.zeros(1))
        fields = dict(
            posture_a=tuple(as_vector(self.posture_a, "posture_a", 3)),
            posture_b=tuple(as_vector(self.posture_b, "posture_b", 3)),
            Am=Am, Bm=Bm, Q=Q,
            K1_0=as_matrix(self.K1_0, "K1_0", (2, 3)),
            K2_0=as_matrix(self.K2_0, "K2_0", (2, p)),
            xm0=as_vector(self.xm0, "xm0", 3),
            r=as_vector(self.r, "r", p),
            horizon=as_positive_scalar(self.horizon, "horizon"),
            output_spacing=as_positive_scalar(self.output_spacing,
                                              "output_spacing"))
        if self.robot is not None:
            if not isinstance(self.robot, (RobotOptions, DynamicRobot)):
                raise TypeError(f"robot: expected a RobotOptions, a "
                                f"DynamicRobot or None, got "
                                f"{type(self.robot).__name__}")
            fields["robot"] = self.robot.check()
        fields["limits"] = as_limits(self.limits)
        fields["inner_loop"] = as_inner_loop(self.inner_loop)
        as_learning_rate(self.gamma_x, "gamma_x", 3)
        as_learning_rate(self.gamma_r, "gamma_r", p)
        fields["law_options"] = check_law_options(self.law_options)
        horizon, spacing = fields["horizon"], fields["output_spacing"]
        if spacing > horizon:
            raise ValueError(f"output_spacing: must not exceed horizon "
                             f"({horizon}), got {spacing}")
        if not horizon / spacing <= MAX_OUTPUT_POINTS:
            raise ValueError(f"output_spacing: {spacing:g} s over horizon = "
                             f"{horizon:g} s gives more than "
                             f"{MAX_OUTPUT_POINTS:,} output points")
        return fields


def scenario_fields(role, cls=None):
    """Return the names of the `Scenario` fields that play a role.

    Each field declares its roles once, in its metadata (``roles``).

    Parameters
    ----------
    role : str
        A key of `FIELD_ROLES`: ``'law'`` (keywords of `adaptive_law`
        the scenario sets from its own fields), ``'per_run'`` (fields
        that do not change a run's loop) or ``'sweep'`` (fields a sweep
        can set whole).
    cls : type, optional
        A dataclass whose fields declare roles the same way (a subclass
        of `Scenario` with fields of its own); default `Scenario`.

    Returns
    -------
    tuple of str
        The fields, in declaration order.

    Raises
    ------
    ValueError
        If `role` is not a key of `FIELD_ROLES`.
    """
    lookup(FIELD_ROLES, role, "role")
    return tuple(f.name for f in dataclasses.fields(cls or Scenario)
                 if role in f.metadata.get("roles", ()))


#: Keywords of `adaptive_law` a Scenario sets from its own fields.
SCENARIO_LAW_FIELDS = scenario_fields("law")


def paper_scenario():
    """Return the simulation set-up of the paper's Sec. 4.

    Robot A starts at (0.2, 3) heading 90 deg; robot B at (0, 2)
    heading 0 deg, moving with u_b = 2 m/s and r_b = 0.5 rad/s, a circle
    of radius 4 m centred at (0, 6). Reference model
    Am = diag(-10, -2, -50), Bm = I3; Q = diag(100, 10, 10).

    Where the paper is silent or inconsistent we use our reading of
    the paper (:doc:`/paper_reading`): initial gains ``eye(2, 3)``
    (the paper's "I3" cannot multiply a 3-state error into 2 inputs),
    reference input r = 0, x_m(0) = 0 and unit learning rates (the
    paper's law). The paper gives no horizon; 30 s shows several laps
    of the circle.

    Returns
    -------
    Scenario
        The paper's set-up, named ``'paper'``.
    """
    return Scenario(
        name="paper",
        posture_a=(0.2, 3.0, np.pi / 2),
        posture_b=(0.0, 2.0, 0.0),
        u_b=2.0, r_b=0.5,
        Am=np.diag([-10.0, -2.0, -50.0]), Bm=np.eye(3),
        Q=np.diag([100.0, 10.0, 10.0]),
        K1_0=np.eye(2, 3), K2_0=np.eye(2, 3),
        xm0=np.zeros(3), r=np.zeros(3),
        horizon=30.0, output_spacing=0.01,
        description="paper Sec. 4: circle of radius 4 m, A starts 1 m off")
