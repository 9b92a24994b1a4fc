"""The trajectory-tracking loop of robot A around reference robot B."""

import control as ct

from .._validation import check_keywords, keywords_of
from .control.command import velocity_command
from .models.kinematics import unicycle
from .models.posture import ERROR_LABELS, posture_error

__all__ = ["tracking_loop", "TRACKING_OUTPUTS",
           "CONTROL_OUTPUTS", "diagnostic_outputs"]

#: Outputs of every tracking loop: postures of A and B, then the error.
TRACKING_OUTPUTS = ["x_a", "y_a", "psi_a", "x_b", "y_b", "psi_b",
                    *ERROR_LABELS]
#: Further outputs: robot A's commands and the controller output.
CONTROL_OUTPUTS = ["u_a", "r_a", "u[0]", "u[1]"]
# What tracking_loop passes on to control.interconnect (it sets the rest).
_LOOP_KEYWORDS = keywords_of(ct.interconnect, exclude=(
    "syslist", "inputs", "outputs", "name"))


def diagnostic_outputs(blocks, kept=()):
    """Return the outputs of `blocks` a loop may leave unconnected.

    The adaptive term ``u_ad[j]`` of a law with features, and the
    command deficit ``du[j]`` of a limited command block when no block
    reads it (a controller without a reference model), unless `kept`.
    """
    read = {label for block in blocks for label in block.input_labels}
    return sorted({label for block in blocks for label in block.output_labels
                   if label.startswith("u_ad[")
                   or (label.startswith("du[") and label not in read)}
                  - set(kept))


def tracking_loop(controller, *extra_blocks, robot_a=None, robot_b=None,
                  extra_outputs=(), command=None, name="twr_loop", **kwargs):
    """Join robots, posture error and a controller into one loop.

    Blocks, connected by signal name with `control.interconnect`:
    reference robot B (inputs ``u_b, r_b``), robot A (inputs ``u_a,
    r_a``), the posture error (eq. 13), the command block
    ``u_a = u_b - u_1, r_a = r_b - u_2`` and the controller, which
    reads any of ``x_e, y_e, psi_e, u_b, r_b`` (and ``xm[i], r[k]``) and
    writes ``u[0], u[1]``.

    Parameters
    ----------
    controller : control.InputOutputSystem
        The control law, e.g. `twr_adaptive_law`.
    *extra_blocks : control.InputOutputSystem
        Further blocks, e.g. the reference model for MRAC.
    robot_a, robot_b : control.InputOutputSystem, optional
        Replacements of the kinematic robots (same signal names), e.g.
        `realistic_robot`.
    extra_outputs : sequence of str, optional
        Further signals to output after `CONTROL_OUTPUTS`, e.g.
        `ROBOT_OUTPUTS` of a realistic robot A.
    command : sequence of control.InputOutputSystem, optional
        The blocks from ``u_b, r_b, u[0], u[1]`` to ``u_a, r_a`` (e.g.
        ``ControllerBlocks.command``: clipping to limits, an inner
        velocity loop); default ``[velocity_command()]``.
    name : str, optional
        Name of the loop.
    **kwargs
        Passed on to `control.interconnect`.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``u_b, r_b`` and the ``r[k]`` read by any block; outputs
        `TRACKING_OUTPUTS` followed by `CONTROL_OUTPUTS` and
        `extra_outputs`.
    """
    check_keywords(kwargs, _LOOP_KEYWORDS, "tracking_loop")
    given = {"controller": controller, "robot_a": robot_a, "robot_b": robot_b,
             **{f"extra_blocks[{i}]": b for i, b in enumerate(extra_blocks)}}
    for label, block in given.items():
        if block is not None and not isinstance(block, ct.InputOutputSystem):
            raise TypeError(f"{label}: expected a control IO system, got "
                            f"{type(block).__name__}")
    command = [velocity_command()] if command is None else list(command)
    for i, block in enumerate(command):
        if not isinstance(block, ct.InputOutputSystem):
            raise TypeError(f"command[{i}]: expected a control IO system, "
                            f"got {type(block).__name__}")
    blocks = [robot_b if robot_b is not None else unicycle("b"),
              robot_a if robot_a is not None else unicycle("a"),
              posture_error(), *command, controller, *extra_blocks]
    reference = sorted({label for block in blocks
                        for label in block.input_labels
                        if label.startswith("r[")},
                       key=lambda s: int(s[2:-1]))
    kwargs.setdefault("ignore_outputs", diagnostic_outputs(blocks,
                                                           extra_outputs))
    return ct.interconnect(blocks, inputs=["u_b", "r_b", *reference],
                           outputs=(TRACKING_OUTPUTS + CONTROL_OUTPUTS
                                    + list(extra_outputs)),
                           name=name, **kwargs)
