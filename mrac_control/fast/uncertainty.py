"""The uncertainty study of `mrac_control.analysis` on the batch path."""

import numpy as np

from ..twr.studies.uncertainty import STUDY_CONTROLLERS, STUDY_SIGNALS
from ..twr.studies.uncertainty import uncertainty_study as _study
from ..twr.batch.simulate import simulate_batch

__all__ = ["uncertainty_study", "batch_runner"]


def batch_runner(runs, controller, T):
    """Integrate the runs of one controller with `simulate_batch`.

    Returns the dict `mrac_control.twr.studies.uncertainty.simulate_runs`
    returns (diverged runs flagged, NaN after their stop).
    """
    batch = simulate_batch(runs, T, controller=controller,
                           on_divergence="flag")
    out = {key: batch.signal(key, missing=np.nan) for key in STUDY_SIGNALS}
    return dict(out, time=np.asarray(batch.time),
                diverged=np.asarray(batch.diverged, dtype=bool))


def uncertainty_study(controllers=STUDY_CONTROLLERS, grid=None, base=None,
                      T=30.0, *, progress=False):
    """Run `mrac_control.analysis.uncertainty_study` on the batch path.

    Same arguments and result; each controller's runs are integrated
    together by `simulate_batch` (compiled with numba when available).

    Parameters
    ----------
    controllers : sequence of str, optional
        Names of `mrac_control.twr.CONTROLLERS`.
    grid : dict, optional
        Case name -> (RobotOptions, t_change); default
        `mrac_control.analysis.uncertainty_grid()`.
    base : Scenario, optional
        The scenario every case changes; default `paper_scenario()`.
    T : float, optional
        Horizon (s); default 30.
    progress : bool, optional
        Show a progress bar over the controllers. Default False.

    Returns
    -------
    pandas.DataFrame
        One row per (controller, case), as
        `mrac_control.analysis.uncertainty_study`.
    """
    return _study(controllers, grid, base, T, runner=batch_runner,
                  progress=progress)
