"""Block diagrams of a two-block loop: the boxes, the argument checks."""

import matplotlib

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
