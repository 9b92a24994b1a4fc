"""Connection table and block-diagram drawing of interconnected systems."""

import itertools

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from mrac_control import connection_table, draw_block_diagram  # noqa: E402
from mrac_control.sim.diagram import Connection  # noqa: E402
from mrac_control.twr import build_loop, paper_scenario  # noqa: E402


@pytest.fixture(scope="module")
def twr_loop():
    return build_loop(paper_scenario())[0]


def test_twr_loop_has_the_named_connections(twr_loop):
    table = connection_table(twr_loop)
    internal = {(c.source, c.source_signal, c.dest, c.dest_signal)
                for c in table if c.kind == "internal"}
    expected = set()
    for sig in ("x_e", "y_e", "psi_e"):
        expected.add(("posture_error", sig, "mrac", sig))
    for robot in ("a", "b"):
        for coord in ("x", "y", "psi"):
            sig = f"{coord}_{robot}"
            expected.add((f"robot_{robot}", sig, "posture_error", sig))
    for i in range(3):
        expected.add(("refmodel", f"xm[{i}]", "mrac", f"xm[{i}]"))
    for j in range(2):
        expected.add(("mrac", f"u[{j}]", "command", f"u[{j}]"))
    for sig in ("u_a", "r_a"):
        expected.add(("command", sig, "robot_a", sig))
    assert internal == expected  # and nothing else
    assert all(c.gain == 1 for c in table)

    inputs = {(c.source_signal, c.dest) for c in table if c.kind == "input"}
    assert inputs == ({(s, b) for s in ("u_b", "r_b")
                       for b in ("robot_b", "command")}
                      | {(f"r[{k}]", b) for k in range(3)
                         for b in ("mrac", "refmodel")})
    outputs = {(c.source, c.dest_signal) for c in table if c.kind == "output"}
    assert ("command", "u_a") in outputs and ("mrac", "u[1]") in outputs
    assert ("posture_error", "psi_e") in outputs
    assert len(outputs) == 13


def test_connection_strings(twr_loop):
    lines = [str(c) for c in connection_table(twr_loop)]
    assert "posture_error.x_e -> mrac.x_e" in lines
    assert "mrac.u[0] -> command.u[0]" in lines
    assert "u_b -> robot_b.u_b" in lines
    assert "command.u_a -> u_a" in lines


def test_explicit_connections_and_gains():
    P = ct.ss(-1, 1, 1, 0, inputs="u", outputs="y", name="P")
    C = ct.ss(0, 1, 2, 3, inputs="e", outputs="v", name="C")
    loop = ct.interconnect([C, P], connections=[["P.u", "C.v"],
                                                ["C.e", "-P.y"]],
                           inplist=["C.e"], outlist=["P.y"],
                           inputs="w", outputs="z", name="explicit")
    table = connection_table(loop)
    assert Connection(None, "w", "C", "e", 1.0) in table
    assert Connection("C", "v", "P", "u", 1.0) in table
    assert Connection("P", "y", "C", "e", -1.0) in table
    assert Connection("P", "y", None, "z", 1.0) in table
    assert len(table) == 4
    assert str(Connection("P", "y", "C", "e", -1.0)) == \
        "P.y -> C.e  (gain -1)"


def test_connection_table_wants_an_interconnected_system():
    with pytest.raises(TypeError, match="^sys:"):
        connection_table(ct.ss(-1, 1, 1, 0))


def _boxes(fig):
    return {p.get_gid()[len("block:"):]: p
            for ax in fig.axes for p in ax.patches
            if (p.get_gid() or "").startswith("block:")}


def test_draw_twr_loop(twr_loop):
    fig = draw_block_diagram(twr_loop)
    try:
        assert isinstance(fig, Figure)
        boxes = _boxes(fig)
        assert sorted(boxes) == sorted(b.name for b in twr_loop.syslist)
        assert len(boxes) == len(twr_loop.syslist) == 6
        # Boxes do not overlap.
        for a, b in itertools.combinations(boxes.values(), 2):
            ea, eb = a.get_extents(), b.get_extents()
            assert not ea.overlaps(eb)
        texts = {t.get_text() for t in fig.axes[0].texts}
        for label in ("x_e, y_e, psi_e", "x_b, y_b, psi_b",
                      "x_a, y_a, psi_a", "xm[0..2]", "u[0], u[1]",
                      "u_a, r_a", "u_b, r_b", "r[0..2]"):
            assert label in texts, label
        assert "12 states" in texts and "static" in texts
        # The loop closing x_a, y_a, psi_a is drawn, besides the output.
        assert [t.get_text() for t in fig.axes[0].texts].count(
            "x_a, y_a, psi_a") == 2
        assert fig.axes[0].get_title() == twr_loop.name
    finally:
        plt.close(fig)


def test_draw_into_given_axes_and_without_outputs(twr_loop):
    fig, (ax1, ax2) = plt.subplots(2, 1)
    try:
        assert draw_block_diagram(twr_loop, ax=ax2, show_outputs=False,
                                  title="Fig. 2") is fig
        assert len(_boxes(fig)) == 6
        assert ax2.get_title() == "Fig. 2"
        assert not any((t.get_gid() or "").startswith("output:")
                       for t in ax2.texts)
    finally:
        plt.close(fig)


def test_draw_feedback_loop_with_summing_junction():
    P = ct.ss(-1, 1, 1, 0, inputs="u", outputs="y", name="P")
    C = ct.ss(0, 1, 2, 3, inputs="e", outputs="u", name="C")
    S = ct.summing_junction(["r", "-y"], "e", name="sum")
    loop = ct.interconnect([P, C, S], inputs="r", outputs="y")
    fig = draw_block_diagram(loop)
    try:
        assert sorted(_boxes(fig)) == ["C", "P", "sum"]
        texts = {t.get_text() for t in fig.axes[0].texts}
        assert {"e", "u", "y", "r"} <= texts
    finally:
        plt.close(fig)


def test_draw_rejects_bad_input(twr_loop):
    with pytest.raises(TypeError, match="^sys:"):
        draw_block_diagram(np.eye(2))
    with pytest.raises(TypeError, match="^show_outputs:"):
        draw_block_diagram(twr_loop, show_outputs="yes")


# ----------------------------------------------------------------------
# Block diagrams of a two-block loop: the boxes, the argument checks.

matplotlib.use("Agg")

import control as ct  # noqa: E402
import pytest  # noqa: E402

from mrac_control import draw_block_diagram  # noqa: E402


def _loop():
    plant = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: x,
                     inputs="u", outputs="y", states=1, name="plant")
    ctrl = ct.nlsys(lambda t, x, u, p: u, lambda t, x, u, p: -2 * x,
                    inputs="y", outputs="u", states=1, name="ctrl")
    return ct.interconnect([plant, ctrl], inputs=[], outputs=["y"],
                           name="loop")


def test_each_block_is_a_box_and_the_figure_fits_the_diagram():
    fig = draw_block_diagram(_loop())
    ax = fig.axes[0]
    gids = sorted(p.get_gid() for p in ax.patches if p.get_gid())
    assert gids == ["block:ctrl", "block:plant"]
    assert ax.get_title() == "loop"
    assert 0 < fig.get_figwidth() <= 18.0 + 1e-9
    texts = {t.get_text() for t in ax.texts}
    assert any("plant" in t for t in texts) and any("ctrl" in t for t in texts)


def test_show_outputs_must_be_a_bool():
    with pytest.raises(TypeError, match="^show_outputs: expected a bool, got str"):
        draw_block_diagram(_loop(), show_outputs="no")
    with pytest.raises(TypeError, match="^sys:"):
        draw_block_diagram(ct.ss(-1, 1, 1, 0))


def test_a_straight_signal_is_labelled_above_its_arrow():
    from matplotlib.text import Annotation
    ax = draw_block_diagram(_loop(), show_outputs=False).axes[0]
    arrows = [t for t in ax.texts if isinstance(t, Annotation)
              and t.get_text() == "" and t.xy[1] == t.xyann[1]
              and t.xy[0] > t.xyann[0]]
    labels = [t for t in ax.texts if not isinstance(t, Annotation)
              and t.get_text() == "y" and t.get_gid() is None]
    assert len(arrows) == 1 and len(labels) == 1
    (x0, y0), (x1, _) = arrows[0].xyann, arrows[0].xy
    lx, ly = labels[0].get_position()
    assert x0 < lx < x1 and ly > y0


def test_a_wide_diagram_is_scaled_to_eighteen_inches():
    blocks = [ct.nlsys(None, lambda t, x, u, p: u, inputs=f"s{k}",
                       outputs=f"s{k + 1}", name=f"b{k}") for k in range(12)]
    chain = ct.interconnect(blocks, inputs=["s0"], outputs=["s12"],
                            name="chain")
    fig = draw_block_diagram(chain)
    assert fig.get_figwidth() == pytest.approx(18.0)
    assert fig.get_figheight() < 18.0


def test_outputs_leave_from_the_top_of_their_box():
    from matplotlib.text import Annotation
    ax = draw_block_diagram(_loop()).axes[0]
    box = next(p for p in ax.patches if p.get_gid() == "block:plant")
    top = box.get_y() + box.get_height()
    starts = [t.xyann for t in ax.texts if isinstance(t, Annotation)
              and t.get_text() == "" and t.xy[1] > t.xyann[1]
              and abs(t.xyann[1] - top) < 0.05]
    assert len(starts) == 1
    assert box.get_x() < starts[0][0] < box.get_x() + box.get_width()
