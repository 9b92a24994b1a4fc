"""The Bullet Husky (`mrac_control.twr.bullet`): a robot we did not write.

Short runs (a few seconds of simulated time). The geometry is compared
with the numbers of ``husky/husky.urdf`` (wheel cylinders of radius
0.17775 m, wheel joints at x = +-0.256 m, y = +-0.2854 m, chassis link
``base_link`` of 33.455 kg); the straight line with the commanded speed;
the circle runs with bounds stated from the start offset.
"""

import importlib
import inspect
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

pybullet = pytest.importorskip("pybullet")

from mrac_control import twr  # noqa: E402
from mrac_control.twr.metrics import tracking_metrics  # noqa: E402
from mrac_control.twr import bullet  # noqa: E402
from mrac_control.twr.bullet import (HeldCommand, HuskyOptions,  # noqa
                                     husky_geometry, simulate_bullet)
from mrac_control.twr.studies import husky  # noqa: E402
from mrac_control.twr.loop import CONTROL_OUTPUTS, TRACKING_OUTPUTS  # noqa: E402

CIRCLE = twr.circle(radius=4.0, speed=0.8)


class Hold(HeldCommand):
    """The held command, counting its calls."""

    calls = 0

    def step(self, t, measured_posture, reference):
        self.calls += 1
        return super().step(t, measured_posture, reference)


def distance(response):
    return np.hypot(response.outputs["x_e"], response.outputs["y_e"])


# --- geometry -------------------------------------------------------------

def test_geometry_is_read_from_the_urdf():
    g = husky_geometry()
    assert g.wheel_radius == pytest.approx(0.17775, abs=1e-6)
    assert g.track_width == pytest.approx(2 * 0.2854, abs=1e-6)
    assert g.wheelbase == pytest.approx(2 * 0.256, abs=1e-6)
    assert g.wheel_joints == (2, 3, 4, 5)
    assert g.left_joints == (2, 4) and g.right_joints == (3, 5)
    assert g.chassis_mass == pytest.approx(33.455)
    # chassis + four 2.637 kg wheels + six links without inertia (1 kg
    # each in Bullet: footprint, imu, top plate, rail, two bumpers)
    assert g.total_mass == pytest.approx(33.455 + 4 * 2.637 + 6.0)


def test_clearpath_limits_are_the_defaults():
    options = HuskyOptions()
    assert (options.max_speed, options.max_turn_rate) == (1.0, 2.0)


# --- open loop ------------------------------------------------------------

def test_straight_line_at_the_commanded_speed():
    """0.6 m/s held for 3 s: about 0.6 m/s forward, no turn.

    Tolerance 2 %: on a straight line the four wheels pull equally, so
    the only slip is the small longitudinal one of the contact (Bullet's
    friction cone); the motors (50 N m each) reach the wheel speed in a
    few physics steps, so the distance lags by at most a few cm.
    """
    hold = Hold(0.6, 0.0)
    line = twr.straight_line(speed=0.6, duration=3.0)
    run = simulate_bullet(hold, line, horizon=3.0)
    assert hold.calls == 150                         # 3 s / 0.02 s
    late = run.time >= 1.0
    assert np.mean(run.outputs["u_a_true"][late]) == pytest.approx(
        0.6, rel=0.02)
    x, y = run.outputs["x_a_true"], run.outputs["y_a_true"]
    assert x[-1] - x[0] == pytest.approx(0.6 * 3.0, rel=0.02)
    assert np.max(np.abs(y)) < 0.01
    assert np.max(np.abs(run.outputs["psi_a_true"])) < 0.01
    # the wheels were commanded u / R and turn at it
    assert run.outputs["w_R"][0] == pytest.approx(0.6 / 0.17775)
    assert np.mean(run.outputs["w_L_true"][late]) == pytest.approx(
        0.6 / 0.17775, rel=0.01)
    assert not run.info["flipped"]


def test_commands_are_clipped_to_the_limits():
    hold = Hold(3.0, -5.0)
    run = simulate_bullet(hold, twr.straight_line(duration=1.0, speed=0.4),
                          horizon=0.2, robot=HuskyOptions(max_speed=0.5,
                                                    max_turn_rate=0.25))
    assert np.all(run.outputs["u_a"] == 3.0)          # what was asked
    assert np.all(run.outputs["u_a_applied"] == 0.5)  # what was applied
    assert np.all(run.outputs["r_a_applied"] == -0.25)
    b, R = 2 * 0.2854, 0.17775
    assert run.outputs["w_R"][0] == pytest.approx((0.5 - 0.25 * b / 2) / R)
    assert run.outputs["w_L"][0] == pytest.approx((0.5 + 0.25 * b / 2) / R)


# --- determinism ----------------------------------------------------------

def test_a_trajectory_faster_than_the_limits_is_refused():
    with pytest.raises(ValueError, match="trajectory: its speed"):
        simulate_bullet("kanayama", twr.circle(radius=4.0, speed=1.5), horizon=0.2)


def test_adaptive_inner_loop_runs_on_the_husky():
    run = simulate_bullet("mrac", CIRCLE, horizon=1.0, offset=(0, -0.5, 0),
                          inner_loop="adaptive")
    learned = run.outputs["Lambda_r"]
    assert np.all((learned >= 0.05) & (learned <= 2.0))
    assert learned[-1] != 1.0           # it adapted
    assert np.max(np.abs(run.outputs["r_a"])) <= 2.0


def test_same_seed_same_result_bit_for_bit():
    noisy = HuskyOptions(position_noise=0.01, heading_noise=0.01)
    runs = [simulate_bullet("mrac", CIRCLE, horizon=2.0, offset=(0, -0.5, 0),
                            robot=noisy, seed=seed) for seed in (7, 7, 8)]
    assert np.array_equal(runs[0].outputs, runs[1].outputs)
    assert np.array_equal(runs[0].states, runs[1].states)
    assert not np.array_equal(runs[0].outputs, runs[2].outputs)


# --- closed loop ----------------------------------------------------------

@pytest.mark.parametrize("name, final", [("kanayama", 0.02), ("mrac", 0.3)])
def test_controllers_track_a_short_circle_upright(name, final):
    """5 s on the 4 m circle at 0.8 m/s, started 0.5 m off.

    Kanayama's law converges on the unicycle; the paper's MRAC is slower
    (its reference model's poles) and the Husky turns at a fraction of
    the commanded rate, so its bound is looser. Neither may let the
    error grow beyond the start offset (10 % margin for the first
    samples, before the commands act).
    """
    run = simulate_bullet(name, CIRCLE, horizon=5.0, offset=(0.0, -0.5, 0.0))
    d = distance(run)
    assert d[0] == pytest.approx(0.5, abs=0.01)
    assert d.max() < 0.55
    assert d[-1] < final
    assert not run.info["flipped"] and run.info["flip_time"] is None
    assert run.outputs["tilt"].max() < math.radians(10)
    assert not run.diverged
    metrics = tracking_metrics(run)               # the analysis reads it
    assert metrics["final_position"] == pytest.approx(d[-1])
    if name == "mrac":
        assert "mrac_K1[0,0]" in run.state_labels


def test_response_signals_follow_the_package():
    run = simulate_bullet("kanayama", CIRCLE, horizon=0.1)
    for label in (TRACKING_OUTPUTS + CONTROL_OUTPUTS
                  + bullet.BULLET_OUTPUTS):
        assert label in run.output_labels
    np.testing.assert_allclose(run.time, np.arange(6) * 0.02, atol=1e-12)
    ref = CIRCLE.position(run.time)
    np.testing.assert_allclose(run.outputs["x_b"], ref[0])
    # u[0] is the law's output: u_b minus the demand before clipping
    np.testing.assert_allclose(run.outputs["u[0]"],
                               0.8 - run.outputs["u_demand"])
    assert run.outputs["u_a"][-1] == run.outputs["u_a"][-2]


def test_tipping_is_reported():
    """A full-torque start at 5 m/s lifts the front (a wheelie).

    Each motor's 500 N m reaction on the chassis pitches it up by more
    than 0.3 rad, far from the 60 degrees of a flip: with
    ``flip_angle=0.3`` the flag is set at the first sample beyond it
    and stays set; with the default it is not.
    """
    line = twr.straight_line(duration=2.0)
    strong = dict(max_speed=5.0, motor_force=500.0)
    tipped = simulate_bullet(Hold(5.0, 0.0), line, horizon=2.0,
                             robot=HuskyOptions(flip_angle=0.3, **strong))
    tilt, flag = tipped.outputs["tilt"], tipped.outputs["flipped"]
    assert tipped.info["flipped"]
    k = int(np.flatnonzero(tilt > 0.3)[0])
    assert tipped.info["flip_time"] == tipped.time[k]
    assert np.all(flag[:k] == 0) and np.all(flag[k:] == 1)
    upright = simulate_bullet(Hold(5.0, 0.0), line, horizon=2.0,
                              robot=HuskyOptions(**strong))
    assert not upright.info["flipped"] and upright.info["flip_time"] is None
    assert upright.outputs["tilt"].max() < math.radians(60)
    # at rest nearly level: the chassis' centre of mass sits 8.7 cm ahead
    # of the axles' midpoint, so the front contacts (stiffness 3e4 N/m
    # each in the URDF) sink about 2 mm more: a pitch of a few mrad
    assert upright.outputs["tilt"][0] < 0.005


# --- bad input ------------------------------------------------------------

@pytest.mark.parametrize("field", ["max_speed", "max_turn_rate",
                                   "motor_force", "friction", "time_step"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_limits_must_be_positive(field, value):
    with pytest.raises(ValueError, match=f"^{field}:"):
        HuskyOptions(**{field: value})


@pytest.mark.parametrize("sample_time", [0.0, -0.02])
def test_sample_time_must_be_positive(sample_time):
    with pytest.raises(ValueError, match="^sample_time:"):
        simulate_bullet("kanayama", CIRCLE, horizon=1.0,
                        sample_time=sample_time)


def test_unknown_controller_name():
    with pytest.raises(ValueError, match="^controller: unknown name"):
        simulate_bullet("no_such_law", CIRCLE, horizon=1.0)


def test_controller_without_step():
    with pytest.raises(TypeError, match="^controller:"):
        simulate_bullet(42, CIRCLE, horizon=1.0)


def test_controller_at_another_sample_time():
    with pytest.raises(ValueError, match="^controller: sampled at"):
        simulate_bullet(Hold(0.1, 0.0, sample_time=0.05), CIRCLE,
                        horizon=1.0, sample_time=0.02)


def test_other_bad_arguments():
    with pytest.raises(TypeError, match="^trajectory:"):
        simulate_bullet("kanayama", "circle", horizon=1.0)
    with pytest.raises(TypeError, match="^robot:"):
        simulate_bullet("kanayama", CIRCLE, horizon=1.0, robot="husky")
    with pytest.raises(ValueError, match="^horizon:"):
        simulate_bullet("kanayama", CIRCLE, horizon=0.01, sample_time=0.02)
    with pytest.raises(TypeError, match="^seed:"):
        simulate_bullet("kanayama", CIRCLE, horizon=1.0, seed=-1)
    with pytest.raises(ValueError, match="^discretization: only"):
        simulate_bullet(HeldCommand(0.1, 0.0), CIRCLE, horizon=1.0,
                        discretization="euler")
    with pytest.raises(ValueError, match="^flip_angle:"):
        HuskyOptions(flip_angle=4.0)
    with pytest.raises(ValueError, match="^urdf: cannot load"):
        husky_geometry(HuskyOptions(urdf="no/such.urdf"))


# --- optional dependency --------------------------------------------------

def test_missing_pybullet_gives_the_extra(monkeypatch):
    """With pybullet hidden the import names the extra to install."""
    for name in ("mrac_control.twr.bullet", "mrac_control.twr.models.bullet_world"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.setitem(sys.modules, "pybullet", None)
    with pytest.raises(ImportError, match=r'pip install "mrac_control\['
                                          r'bullet\]"'):
        importlib.import_module("mrac_control.twr.bullet")


def test_twr_does_not_import_pybullet():
    code = ("import sys, mrac_control.twr; "
            "print('pybullet' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "False"


# --- efficiency (what the Husky does with a command) ---------------------

def test_efficiency_table_of_a_skid_steer():
    """A skid steer turns slower than its wheels say: 0 < r / r_c < 1.

    And in Bullet the fraction depends on the heading: its two friction
    directions per contact lie along the world axes and are solved
    separately (bullet3 issue 2590), so a wheel sliding sideways meets
    less friction at 45 degrees than along an axis, and the robot turns
    more easily there.
    """
    table = husky.husky_efficiency(speeds=(0.5,), turn_rates=(0.0, 0.5),
                                   headings=(0.0, math.pi / 4))
    assert list(table.columns) == list(husky.EFFICIENCY_COLUMNS)
    assert len(table) == 4 and not table["flipped"].any()
    turning = table[table["r_command"] == 0.5].set_index("heading")
    eta = turning["turning_efficiency"]
    assert np.all((eta > 0.05) & (eta < 1.0))
    assert eta[math.pi / 4] > 2 * eta[0.0]
    assert np.isnan(table[table["r_command"] == 0.0][
        "turning_efficiency"]).all()
    straight = table[table["r_command"] == 0.0]["forward_efficiency"]
    np.testing.assert_allclose(straight, 1.0, rtol=0.02)  # as the line


def test_fit_of_a_table_with_known_ratios():
    """u = 0.9 u_c and r = 0.4 r_c give the slip (0.9, 0.4) exactly."""
    u_c = np.array([0.2, 0.5, 1.0, 0.0])
    r_c = np.array([0.5, 0.0, 2.0, 1.0])
    table = pd.DataFrame({"u_command": u_c, "r_command": r_c,
                          "u": 0.9 * u_c, "r": 0.4 * r_c})
    options = husky.fit_husky_options(table, max_wheel_speed=10.0)
    assert options.slip == pytest.approx((0.9, 0.4))
    assert options.wheel_radius == pytest.approx(0.17775, abs=1e-6)
    assert options.track_width == pytest.approx(0.5708, abs=1e-6)
    assert options.max_wheel_speed == 10.0
    with pytest.raises(ValueError, match="^table: missing"):
        husky.fit_husky_options(table.drop(columns="r"))
    with pytest.raises(ValueError, match="^table: no non-zero r_command"):
        husky.fit_husky_options(table.assign(r_command=0.0))


def test_efficiency_figure():
    rows = [{"u_command": u, "r_command": r, "heading": h,
             "window_heading": h, "u": u, "r": 0.3 * r,
             "forward_efficiency": 1.0, "turning_efficiency": 0.3,
             "flipped": False}
            for u in (0.5, 1.0) for r in (0.5, 1.0) for h in (0.0, 0.5)]
    fig = husky.plot_husky_efficiency(pd.DataFrame(rows))
    assert len(fig.axes) == 2
    assert len(fig.axes[0].lines) == 2                  # one per r_c
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), 0.3)
    with pytest.raises(ValueError, match="^table: missing"):
        husky.plot_husky_efficiency(pd.DataFrame({"u": [1.0]}))


def test_prediction_side_by_side_on_a_straight_line():
    """On a line from the start both robots stay on it: errors ~0.

    The model (slip 1, no noise) tracks exactly; the Husky drives
    straight with both sides' wheels equal, so its error stays within a
    centimetre (the settling of the contacts at the start).
    """
    line = twr.straight_line(speed=0.5, duration=3.0)
    table = husky.husky_prediction(("kanayama",), line, horizon=1.0,
                                   offset=(0.0, 0.0, 0.0),
                                   options=twr.RobotOptions(
                                       wheel_radius=0.17775,
                                       track_width=0.5708))
    assert list(table.columns) == list(husky.PREDICTION_COLUMNS)
    row = table.iloc[0]
    assert row["bullet_late_error"] < 0.01
    assert row["model_late_error"] < 1e-6
    assert not row["bullet_flipped"] and not row["model_diverged"]
    with pytest.raises(ValueError, match="^controllers: unknown"):
        husky.husky_prediction(("nope",))
    with pytest.raises(ValueError, match="^late_fraction: at most 1"):
        husky.husky_prediction(late_fraction=1.5)


def test_efficiency_bad_input():
    with pytest.raises(ValueError, match="^speeds: beyond"):
        husky.husky_efficiency(speeds=(1.5,))
    with pytest.raises(ValueError, match="^turn_rates: needs"):
        husky.husky_efficiency(turn_rates=())
    with pytest.raises(ValueError, match="^window: at most"):
        husky.husky_efficiency(hold=0.2, window=0.3)
    with pytest.raises(ValueError, match="^u:"):
        HeldCommand(float("nan"), 0.0)


# --- the house checks, for a module twr does not export -------------------

def _public():
    """Qualified names of the two modules' public functions, classes and
    the public methods and properties those classes define."""
    names = []
    for module in (bullet, husky):
        for name in module.__all__:
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            qualified = f"{module.__name__}.{name}"
            names.append(qualified)
            if inspect.isclass(obj) and obj.__module__.startswith(
                    "mrac_control"):
                names += [f"{qualified}.{attr}"
                          for attr, value in vars(obj).items()
                          if not attr.startswith("_") and (
                              inspect.isfunction(value)
                              or isinstance(value, property))]
    return names


@pytest.mark.parametrize("qualified", _public())
def test_docstrings_validate(qualified):
    validate = pytest.importorskip("numpydoc.validate").validate
    ignored = {"ES01", "EX01", "SA01"}
    errors = [(code, msg) for code, msg in validate(qualified)["errors"]
              if code not in ignored]
    assert errors == []


@pytest.mark.parametrize("func, args", [
    (simulate_bullet, ("kanayama", CIRCLE)), (husky_geometry, ()),
    (HuskyOptions, ()), (HeldCommand, (0.1, 0.0)),
    (husky.husky_efficiency, ()), (husky.fit_husky_options, (None,)),
    (husky.plot_husky_efficiency, (None,)), (husky.husky_prediction, ())])
def test_unknown_keyword_is_a_type_error(func, args):
    with pytest.raises(TypeError, match="unexpected keyword argument|"
                                        "^not_a_keyword: unknown keyword"):
        func(*args, not_a_keyword=1)


def test_design_limits_only_for_a_named_controller():
    controller = twr.TrackingController(twr.paper_scenario(), 0.02)
    with pytest.raises(ValueError, match="design_limits"):
        simulate_bullet(controller, CIRCLE, horizon=0.1, design_limits=False)
