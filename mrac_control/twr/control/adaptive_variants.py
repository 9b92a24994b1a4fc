"""MRAC variants for the robot: uncertainty features, matched models.

Four controllers next to the paper's ``'mrac'``, each a factory
returning `ControllerBlocks` (registered by name in
`mrac_control.twr.CONTROLLERS`). All keep the law's block name
``'mrac'`` (gains ``mrac_K1[j,i]``, ``mrac_K2[j,k]``, ``mrac_W[k,j]``)
and the scenario's learning rates Gamma_x, Gamma_r (identity for the
paper's scenario) and ``law_options``; what they add:

``'mrac_bias'``
    the paper's reference model and law plus the feature phi = 1,
    learning rate `BIAS_GAMMA_W` (2).
``'mrac_feedforward'``
    plus the features phi = (u_b, r_b), read from the loop's inputs;
    learning rate `FEEDFORWARD_GAMMA_W` (1): with u_b = 2 m/s the
    effective rate Gamma_w phi^2 of the first feature is already 4.
``'mrac_matched'``
    the reference model of `mrac_control.matched_reference_model` with
    the LQR design of `mrac_control.twr.lqr_law` (weights `LQR_Q`,
    `LQR_R`) at the scenario's operating point, Am = A - B K, Bm = B,
    so the matching condition holds; the gains start at the ideal
    K1(0) = K, K2(0) = I. The Lyapunov weight is ``scenario.Q``.
``'mrac_matched_bias'``
    the same plus phi = 1 with `BIAS_GAMMA_W`.

With constant slip :math:`(\\kappa_u, \\kappa_r)` the robot moves with
:math:`\\kappa_u u_a = \\kappa_u (u_b - u_1)`, so at zero error the law
must output :math:`u = (u_b (1 - 1/\\kappa_u), r_b (1 - 1/\\kappa_r))`;
the bias weight that does it is :math:`W = -u^T`, the feedforward one
:math:`W = \\operatorname{diag}(1/\\kappa_u - 1, 1/\\kappa_r - 1)`
(valid on any trajectory, not only at one (u_b, r_b)).
"""

import numpy as np

from ...blocks.features import external_features
from ...blocks.gains import initial_state
from ...design.matching import matched_reference_model
from ...blocks.refmodel import lyapunov_matrix, reference_model
from .baselines import LQR_Q, LQR_R
from .controller_blocks import ControllerBlocks
from .mrac import law_options, twr_adaptive_law
from .registry import register
from ..models.posture import ERROR_LABELS, linearized_plant

__all__ = ["BIAS_GAMMA_W", "FEEDFORWARD_GAMMA_W"]

#: Learning rate of the bias feature (1/s per (m/s) of error signal).
BIAS_GAMMA_W = 2.0
#: Learning rate of the feedforward features (u_b, r_b).
FEEDFORWARD_GAMMA_W = 1.0


def _law_inputs(p, extra=()):
    return (list(ERROR_LABELS) + [f"xm[{i}]" for i in range(3)]
            + [f"r[{k}]" for k in range(p)] + list(extra))


def _variant(scenario, Am, Bm, K1_0, K2_0, features, gamma_w, extra_inputs,
             name, fixed_gains):
    """Build the law and its reference model; return ControllerBlocks."""
    scenario = scenario.check()
    options = law_options(scenario)
    if features is not None:
        options.update(features=features, gamma_w=gamma_w)
    p = K2_0.shape[1]
    law = twr_adaptive_law(lyapunov_matrix(Am, scenario.Q), K1_0=K1_0,
                           K2_0=K2_0, gamma_x=scenario.gamma_x,
                           gamma_r=None if p != scenario.Bm.shape[1]
                           else scenario.gamma_r,
                           name=name, inputs=_law_inputs(p, extra_inputs),
                           **options)
    refmodel = reference_model(Am, Bm)
    W_0 = initial_state(law)[K1_0.size + K2_0.size:]

    def state_of(run):
        K1, K2 = ((K1_0, K2_0) if fixed_gains
                  else (np.asarray(run.K1_0), np.asarray(run.K2_0)))
        return {name: np.concatenate([np.ravel(K1), np.ravel(K2), W_0]),
                refmodel.name: np.asarray(run.xm0, dtype=float)}

    return ControllerBlocks((law, refmodel), state_of(scenario), state_of)


def _paper(scenario, features, gamma_w, extra_inputs, name):
    scenario = scenario.check()
    return _variant(scenario, scenario.Am, scenario.Bm, scenario.K1_0,
                    scenario.K2_0, features, gamma_w, extra_inputs, name,
                    fixed_gains=False)


def _matched(scenario, features, gamma_w, name):
    scenario = scenario.check()
    plant = linearized_plant(*scenario.operating_point())
    model, K, L = matched_reference_model(plant, "lqr", Q=LQR_Q, R=LQR_R)
    return _variant(scenario, np.asarray(model.A), np.asarray(model.B), K, L,
                    features, gamma_w, (), name, fixed_gains=True)


@register("mrac_bias")
def mrac_bias_controller(scenario, gamma_w=BIAS_GAMMA_W, name="mrac"):
    """The paper's MRAC plus phi = 1, learning rate `gamma_w`."""
    return _paper(scenario, "bias", gamma_w, (), name)


@register("mrac_feedforward")
def mrac_feedforward_controller(scenario, gamma_w=FEEDFORWARD_GAMMA_W,
                                name="mrac"):
    """The paper's MRAC plus phi = (u_b, r_b), the loop's signals."""
    return _paper(scenario, external_features(2), gamma_w, ("u_b", "r_b"),
                  name)


@register("mrac_matched")
def mrac_matched_controller(scenario, name="mrac"):
    """MRAC with Am = A - B K of `lqr_law`, Bm = B, K1(0) = K, K2(0) = I."""
    return _matched(scenario, None, None, name)


@register("mrac_matched_bias")
def mrac_matched_bias_controller(scenario, gamma_w=BIAS_GAMMA_W,
                                 name="mrac"):
    """The LQR-matched MRAC plus phi = 1, learning rate `gamma_w`."""
    return _matched(scenario, "bias", gamma_w, name)
