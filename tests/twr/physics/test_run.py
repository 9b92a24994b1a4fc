"""`simulate_physics`: its options, the engines' door, and runs on Bullet.

The options and the missing-extra errors need no engine; the runs need
pybullet (skipped without it) and last at most 2 s of simulated time.
"""

import importlib
import math
import sys

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr import physics
from mrac_control.twr.physics import (HeldCommand, PhysicsOptions,
                                      caster_robot, husky, simulate_physics)
from mrac_control.twr.physics import engines

CIRCLE = twr.circle(radius=2.0, speed=0.5)


# --- options ------------------------------------------------------------------

def test_options_defaults_and_checks():
    o = PhysicsOptions()
    assert o.time_step is None and o.friction_change is None
    assert o.flip_angle == pytest.approx(math.radians(60))
    assert PhysicsOptions(friction_change=[2, 0.5]).friction_change == (2.0,
                                                                        0.5)
    for field, value in (("time_step", 0.0), ("position_noise", -1.0),
                         ("velocity_noise", -0.1), ("flip_angle", 4.0)):
        with pytest.raises(ValueError, match=f"^{field}:"):
            PhysicsOptions(**{field: value})
    with pytest.raises(ValueError, match="^friction_change: expected"):
        PhysicsOptions(friction_change=(1.0,))
    with pytest.raises(ValueError, match="^friction_change: must be > 0"):
        PhysicsOptions(friction_change=(1.0, 0.0))
    with pytest.raises(TypeError, match="^unwrap_heading:"):
        PhysicsOptions(unwrap_heading=1)


def test_public_names():
    assert sorted(physics.__all__) == sorted([
        "Robot", "husky", "caster_robot", "DriveGeometry", "robot_geometry",
        "simulate_physics", "PhysicsOptions", "HeldCommand",
        "PHYSICS_ENGINES", "engine_available"])
    assert physics.PHYSICS_ENGINES == ("bullet", "mujoco")


# --- the engines' door ----------------------------------------------------------

@pytest.mark.parametrize("engine, package", [("bullet", "pybullet"),
                                             ("mujoco", "mujoco")])
def test_missing_extra_is_one_line(monkeypatch, engine, package):
    monkeypatch.setitem(sys.modules, package, None)     # as if not installed
    with pytest.raises(ImportError) as info:
        engines.engine_world(engine)
    message = str(info.value)
    assert "\n" not in message
    assert f'pip install "mrac_control[{engine}]"' in message
    assert f'pip install ".[{engine}]"' in message
    assert physics.engine_available(engine) == message
    with pytest.raises(ImportError, match=rf"needs {package}, the optional "
                       rf"extra \"{engine}\""):
        simulate_physics("kanayama", CIRCLE, 1.0, engine=engine)


def test_the_bullet_world_module_names_the_extra(monkeypatch):
    monkeypatch.delitem(sys.modules, "mrac_control.twr.physics.bullet_world",
                        raising=False)
    monkeypatch.setitem(sys.modules, "pybullet", None)
    with pytest.raises(ImportError, match=r'pip install "mrac_control\['
                       r'bullet\]"'):
        importlib.import_module("mrac_control.twr.physics.bullet_world")


def test_unknown_engine():
    with pytest.raises(ValueError, match=r"^engine: unknown name 'ode'; "
                       r"choose one of \['bullet', 'mujoco'\]"):
        simulate_physics("kanayama", CIRCLE, 1.0, engine="ode")
    with pytest.raises(ValueError, match="^engine: unknown name"):
        physics.engine_available("ode")


def test_bad_arguments_before_any_engine():
    with pytest.raises(TypeError, match="^robot: expected a Robot"):
        simulate_physics("kanayama", CIRCLE, 1.0, robot="husky")
    with pytest.raises(TypeError, match="^options: expected a PhysicsOptions"):
        simulate_physics("kanayama", CIRCLE, 1.0, options={"time_step": 0.01})
    with pytest.raises(TypeError, match="^trajectory:"):
        simulate_physics("kanayama", "circle", 1.0)


# --- runs on Bullet -------------------------------------------------------------

@pytest.fixture
def bullet():
    return pytest.importorskip("pybullet")


def test_husky_runs_as_simulate_bullet_bit_for_bit(bullet):
    from mrac_control.twr.bullet import HuskyOptions, simulate_bullet

    noisy = dict(position_noise=0.01, heading_noise=0.01)
    new = simulate_physics("mrac", CIRCLE, 1.0, robot=husky(), seed=3,
                           offset=(0, -0.3, 0), inner_loop="adaptive",
                           options=PhysicsOptions(**noisy))
    old = simulate_bullet("mrac", CIRCLE, 1.0, robot=HuskyOptions(**noisy),
                          seed=3, offset=(0, -0.3, 0), inner_loop="adaptive")
    assert new.output_labels == old.output_labels
    assert np.array_equal(new.outputs, old.outputs)
    assert np.array_equal(new.states, old.states)
    assert new.sysname == old.sysname == "bullet_husky"
    assert new.info["robot"] == husky()
    assert old.info["robot"] == HuskyOptions(**noisy)
    assert old.info["geometry"].wheel_joints == (2, 3, 4, 5)


def test_response_info_and_physics_step(bullet):
    run = simulate_physics(HeldCommand(0.2, 0.0), CIRCLE, 0.2,
                           robot=caster_robot(), sample_time=0.02,
                           options=PhysicsOptions(time_step=0.003))
    assert run.engine == "bullet" and run.sysname == "bullet_caster_robot"
    # the largest step <= 3 ms that divides 20 ms: 20 / 7 ms
    assert run.info["time_step"] == pytest.approx(0.02 / 7)
    assert run.info["geometry"].track_width == pytest.approx(0.4)
    assert run.info["robot"] == caster_robot()
    assert run.info["options"].time_step == 0.003
    np.testing.assert_allclose(run.time, 0.02 * np.arange(11), atol=1e-12)
    default = simulate_physics(HeldCommand(0.2, 0.0), CIRCLE, 0.1,
                               robot=caster_robot())
    assert default.info["time_step"] == pytest.approx(0.02 / 5)  # <= 1/240


def test_limits_come_from_the_model(bullet):
    """The caster robot's URDF caps the wheels at 10 rad/s: 1 m/s, and
    in place 2 R w / b = 5 rad/s; a faster command is clipped there and
    a faster reference refused."""
    run = simulate_physics(HeldCommand(3.0, 9.0), CIRCLE, 0.1,
                           robot=caster_robot())
    assert np.all(run.outputs["u_a_applied"] == pytest.approx(1.0))
    assert np.all(run.outputs["r_a_applied"] == pytest.approx(5.0))
    with pytest.raises(ValueError, match="^trajectory: its speed"):
        simulate_physics("kanayama", twr.circle(radius=4.0, speed=1.2), 0.5,
                         robot=caster_robot())


def test_velocity_noise_reaches_an_inner_loop_only(bullet):
    kwargs = dict(robot=caster_robot(), offset=(0, -0.2, 0), seed=5)
    quiet = simulate_physics("kanayama", CIRCLE, 1.0, inner_loop="pi",
                             **kwargs)
    noisy = [simulate_physics("kanayama", CIRCLE, 1.0, inner_loop="pi",
                              options=PhysicsOptions(velocity_noise=0.05),
                              **kwargs) for _ in range(2)]
    assert np.array_equal(noisy[0].outputs, noisy[1].outputs)   # seeded
    assert not np.array_equal(noisy[0].outputs["u_a"], quiet.outputs["u_a"])
    # the posture the controller reads is the true one: no posture noise
    np.testing.assert_array_equal(noisy[0].outputs["x_a"],
                                  noisy[0].outputs["x_a_true"])
    # without an inner loop no velocity is read, so nothing changes
    plain = [simulate_physics("kanayama", CIRCLE, 0.5, options=options,
                              **kwargs)
             for options in (None, PhysicsOptions(velocity_noise=0.05))]
    assert np.array_equal(plain[0].outputs, plain[1].outputs)


def test_a_controller_tracks_the_caster_robot(bullet):
    """2 s of Kanayama's law on a 2 m circle at 0.5 m/s, 0.2 m off: the
    error does not grow beyond the start offset and shrinks."""
    run = simulate_physics("kanayama", CIRCLE, 2.0, robot=caster_robot(),
                           offset=(0.0, -0.2, 0.0))
    d = np.hypot(run.outputs["x_e"], run.outputs["y_e"])
    assert d[0] == pytest.approx(0.2, abs=0.01)
    assert d.max() < 0.22 and d[-1] < 0.1
    assert not run.diverged and not run.info["flipped"]
