"""Scenario variants from named parameters, for sweeps."""

import numpy as np

from ..._validation import as_matrix, as_vector
from ..models.robot import RobotOptions
from ..scenario import Scenario, scenario_fields

__all__ = ["SWEEP_PARAMETERS", "scenario_variant", "cell_value"]

_FIELDS = scenario_fields("sweep")
_COMPONENTS = {"x_a": ("posture_a", 0), "y_a": ("posture_a", 1),
               "psi_a": ("posture_a", 2), "x_b": ("posture_b", 0),
               "y_b": ("posture_b", 1), "psi_b": ("posture_b", 2)}
_OFFSETS = {"dx_a": 0, "dy_a": 1, "heading_offset": 2}
_ROBOT_FIELDS = ("slip", "max_wheel_speed", "saturation", "time_constant",
                 "noise_std", "noise_spacing", "noise_seed", "noise_interpolation",
                 "wheel_radius", "track_width")

#: Parameters a sweep can vary, with their meaning. Whole fields are
#: applied first, then posture components, then offsets and scales.
SWEEP_PARAMETERS = {
    **{name: f"Scenario.{name}" for name in _FIELDS},
    "x_a": "initial x of robot A [m]",
    "y_a": "initial y of robot A [m]",
    "psi_a": "initial heading of robot A [rad]",
    "x_b": "initial x of robot B [m]",
    "y_b": "initial y of robot B [m]",
    "psi_b": "initial heading of robot B [rad]",
    "dx_a": "x of robot A minus the base scenario's [m]",
    "dy_a": "y of robot A minus the base scenario's [m]",
    "heading_offset": "heading of robot A minus the base scenario's [rad]",
    "Q_scale": "Q = Q_scale * base.Q (> 0)",
    "gamma": "scalar learning rate of both K1 and K2 (> 0)",
    **{f"robot.{name}": f"RobotOptions.{name} of robot A"
       for name in _ROBOT_FIELDS},
    "controller": "controller name, see mrac_control.twr.CONTROLLERS",
}


def _number(value, name):
    if isinstance(value, bool) or not np.isscalar(value) \
            or not np.isreal(value):
        raise TypeError(f"{name}: expected a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    return value


def scenario_variant(base, **values):
    """Return a copy of `base` with named parameters changed.

    Parameters
    ----------
    base : Scenario
        The scenario to vary (not changed).
    **values
        Keys of `SWEEP_PARAMETERS` except ``controller``: scenario
        fields (``Q=...``), posture components (``psi_a=...``), offsets
        from the base posture of robot A (``dx_a``, ``dy_a``,
        ``heading_offset``), ``Q_scale``, ``gamma`` and fields of robot
        A's `RobotOptions` as ``robot.<field>`` (``robot.slip=0.8``).

    Returns
    -------
    Scenario
        Not yet checked (`Scenario.check` or the batch does that).

    Raises
    ------
    TypeError
        For an unknown name (the message lists the known ones) or a
        value that is not a number where one is needed.
    ValueError
        For a number that is not finite, or out of its range.
    """
    if not isinstance(base, Scenario):
        raise TypeError(f"base: expected a Scenario, got "
                        f"{type(base).__name__}")
    allowed = set(SWEEP_PARAMETERS) - {"controller"}
    unknown = sorted(set(values) - allowed)
    if unknown:
        raise TypeError(f"{unknown[0]}: not a sweep parameter of a "
                         f"scenario; choose from {sorted(allowed)}")
    changes = {name: values[name] for name in _FIELDS if name in values}
    postures = {}

    def posture(field):
        # The posture a component or offset changes, checked once.
        if field not in postures:
            postures[field] = as_vector(
                changes.get(field, getattr(base, field)), field, 3).tolist()
        return postures[field]

    for name, (field, index) in _COMPONENTS.items():
        if name in values:
            posture(field)[index] = _number(values[name], name)
    for name, index in _OFFSETS.items():
        if name in values:
            posture("posture_a")[index] += _number(values[name], name)
    changes.update({field: tuple(value) for field, value in postures.items()})
    if "Q_scale" in values:
        scale = _number(values["Q_scale"], "Q_scale")
        if scale <= 0:
            raise ValueError(f"Q_scale: must be > 0, got {scale}")
        changes["Q"] = scale * as_matrix(changes.get("Q", base.Q), "Q", (3, 3))
    if "gamma" in values:
        gamma = _number(values["gamma"], "gamma")
        if gamma <= 0:
            raise ValueError(f"gamma: must be > 0, got {gamma}")
        changes["gamma_x"] = changes["gamma_r"] = gamma
    robot = {name[6:]: values[name] for name in values
             if name.startswith("robot.")}
    if robot:
        if "noise_seed" in robot and not isinstance(robot["noise_seed"], str):
            robot["noise_seed"] = int(robot["noise_seed"])
        start = changes.get("robot", base.robot)
        changes["robot"] = (RobotOptions() if start is None
                            else start).replace(**robot)
    return base.replace(**changes)


def cell_value(value):
    """Return a parameter value as a DataFrame cell.

    Numbers stay numbers, arrays become (nested) tuples, IO systems
    (controller blocks) their name; anything else is kept.
    """
    if isinstance(value, str) or value is None:
        return value
    if isinstance(getattr(value, "name", None), str):
        return value.name
    arr = np.asarray(value)
    if arr.dtype == object:
        return value
    if arr.ndim == 0:
        return arr.item()
    return tuple(cell_value(item) for item in arr)
