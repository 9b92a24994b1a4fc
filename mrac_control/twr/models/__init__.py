"""The robots of the tracking loop (layer 1 of the robot application).

The kinematic robot and the body-frame posture error with its linearised
dynamics (paper eqs. 3-19), the realistic robot A (wheels, ground
effects and their schedule, noise), the torque-driven dynamic robot with
its inner velocity loops and robot A's command limits (the physics-engine
robots live in `mrac_control.twr.physics`): blocks and records that the controllers, scenarios and
simulations above use. The public names are re-exported by
`mrac_control.twr`.
"""

__all__ = []
