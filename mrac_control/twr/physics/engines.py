"""The physics engines behind one door: a name, a world class.

Each engine is an optional extra; its world module is imported only when
a run asks for it, and a missing extra gives one line naming it.
"""

import importlib

from ..._validation import lookup

__all__ = ["PHYSICS_ENGINES", "engine_world", "engine_available",
           "robot_geometry"]

#: Engine name -> (its package, the extra that installs it, the world's
#: module in this package, the world's class).
_ENGINES = {
    "bullet": ("pybullet", "bullet", "bullet_world", "BulletWorld"),
    "mujoco": ("mujoco", "mujoco", "mujoco_world", "MujocoWorld"),
}

#: The engines' names, for ``engine=``.
PHYSICS_ENGINES = tuple(_ENGINES)


def _missing(engine):
    package, extra = _ENGINES[engine][:2]
    return (f"engine {engine!r} needs {package}, the optional extra "
            f"\"{extra}\": pip install \"mrac_control[{extra}]\" (from the "
            f"index) or pip install \".[{extra}]\" (from a clone)")


def engine_world(engine):
    """Return the world class of an engine, importing it.

    Parameters
    ----------
    engine : {'bullet', 'mujoco'}
        The engine's name.

    Returns
    -------
    type
        Its world (`BulletWorld` or ``MujocoWorld``).

    Raises
    ------
    ValueError
        For an unknown name.
    ImportError
        If the engine's package is not installed: one line naming the
        extra and the commands that install it.
    """
    if not isinstance(engine, str):
        raise TypeError(f"engine: expected a name, got "
                        f"{type(engine).__name__}")
    package, _, module, name = lookup(_ENGINES, engine, "engine")
    try:
        importlib.import_module(package)
    except ImportError:
        raise ImportError(_missing(engine)) from None
    return getattr(importlib.import_module(f".{module}", __package__), name)


def engine_available(engine):
    """Return why an engine cannot run here, or None if it can.

    Parameters
    ----------
    engine : {'bullet', 'mujoco'}
        The engine's name.

    Returns
    -------
    str or None
        The one-line missing-extra message, or None.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    try:
        engine_world(engine)
    except ImportError as exc:
        return str(exc)
    return None


def robot_geometry(robot=None, engine="bullet"):
    """Return a robot's drive as an engine reads it from the model.

    Loads the robot (no ground) and resolves its wheels, sizes, limits
    and masses, as a run would.

    Parameters
    ----------
    robot : Robot, optional
        Default `husky`.
    engine : {'bullet', 'mujoco'}, optional
        Default ``'bullet'``.

    Returns
    -------
    DriveGeometry
        Wheels, R, b, limits and masses.

    Raises
    ------
    ValueError
        If the model cannot be loaded or its drive not found (see
        `find_drive`).
    ImportError
        If the engine's extra is missing.

    Examples
    --------
    >>> from mrac_control.twr import physics
    >>> g = physics.robot_geometry(physics.caster_robot())
    >>> round(g.wheel_radius, 3), round(g.track_width, 3), g.total_mass
    (0.1, 0.4, 6.0)
    """
    from .robot import husky

    world = engine_world(engine)
    with world(husky() if robot is None else robot, ground=False) as w:
        return w.geometry
