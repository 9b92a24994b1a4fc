"""The result of a batch simulation: many runs on one time grid."""

import numpy as np

from ..metrics.tracking import metrics_from_arrays
from ...engine.runners import group_outputs
from ..guards import wheel_limits, windup_error
from ...blocks.gains import gain_blocks
from ...sim.results import SimulationResponse

__all__ = ["BatchResponse", "METRIC_SIGNALS"]

#: Outputs `metrics_from_arrays` reads, in its argument order.
METRIC_SIGNALS = ("x_e", "y_e", "psi_e", "u[0]", "u[1]", "u_a", "r_a")


class BatchResponse:
    """Result of `simulate_batch`: all runs on one time grid.

    Runs that share a loop structure (the same controller and robot
    model) form a group; a group's states are in the order of its loop's
    ``state_labels``, the names `mrac_control.twr.build_loop` gives.

    Parameters
    ----------
    time : array_like, (nt,)
        Output times.
    groups : list of Group
        The groups of runs, as `simulate_batch` formed them.
    outcomes : list of Outcome
        The integration result of each group (states, status, stop
        times, evaluations).
    engines : list of str
        The engine that ran each group.
    specialise : bool, optional
        Whether the compiled groups ran specialised modules (the
        outputs are evaluated by the same ones). Default False.

    Attributes
    ----------
    time : ndarray, (nt,)
        Output times.
    groups : list of Group
        The groups of runs (see `mrac_control.twr.batch`).
    controllers : list of str
        Controller name of each run.
    scenarios : list of Scenario
        The runs' checked scenarios.
    nfev : ndarray of int, (N,)
        Right-hand-side evaluations of each run.
    status : ndarray of int, (N,)
        0: the run reached the horizon; 1: a state stopped being finite;
        2: a gain or a command reached its bound (``gain_bound``,
        ``velocity_bound``, windup); 3: the step budget was spent.
    diverged : ndarray of bool, (N,)
        ``status != 0``.
    t_stop : ndarray, (N,)
        Time at which a diverged run stopped (its states are NaN after).
    engine : list of str
        The engine of each run: ``'compiled_dopri'``, ``'compiled'`` or
        ``'generated'`` (`mrac_control.sim.engines.ENGINES`).
    """

    def __init__(self, time, groups, outcomes, engines, specialise=False):
        self.time = np.asarray(time, dtype=float)
        self._specialise = specialise
        self.groups = groups
        self._outcomes = outcomes
        N = sum(len(g.runs) for g in groups)
        self._where = [None] * N
        for g, group in enumerate(groups):
            for k, run in enumerate(group.runs):
                self._where[run] = (g, k)
        self.controllers = [groups[g].names[k] for g, k in self._where]
        self.scenarios = [groups[g].scenarios[k] for g, k in self._where]
        self.engine = [engines[g] for g, _ in self._where]
        self.nfev = self._per_run(lambda o: o.nfev)
        self.status = self._per_run(lambda o: o.status)
        self.t_stop = self._per_run(lambda o: o.t_stop)
        self.diverged = self.status != 0
        self._outputs = [None] * len(groups)

    def _per_run(self, get):
        return np.array([get(self._outcomes[g])[k] for g, k in self._where])

    def __len__(self):
        return len(self._where)

    def __repr__(self):
        return (f"<BatchResponse: {len(self)} runs in {len(self.groups)} "
                f"loop structure(s), {self.time.size} time points>")

    def _group_outputs(self, g):
        if self._outputs[g] is None:
            group, outcome = self.groups[g], self._outcomes[g]
            self._outputs[g] = group_outputs(
                group, self.engine[group.runs[0]], self._specialise,
                outcome.states, self.time, outcome.method)
        return self._outputs[g]

    def _stack(self, rows_of):
        """Stack one (nt,) row per run from the groups."""
        out = np.empty((len(self), self.time.size))
        for g, group in enumerate(self.groups):
            out[group.runs] = rows_of(g)
        return out

    def signal(self, label, missing=None):
        """Return one output or state of every run, (N, nt).

        Parameters
        ----------
        label : str
            An output label, or else a state label, of the loops.
        missing : float, optional
            Value of the runs whose loop has no such signal (e.g. NaN
            for the torques of a kinematic robot); default None: raise.

        Returns
        -------
        ndarray, (N, nt)
            The signal of each run (NaN after a diverged run's stop).

        Raises
        ------
        ValueError
            If some run's loop has no output or state of that name and
            `missing` is None.
        """
        def rows(g):
            code = self.groups[g].code
            if label in code.output_labels:
                return self._group_outputs(g)[:, code.output_labels.index(label)]
            if label in code.state_labels:
                return self._outcomes[g].states[:, code.state_labels.index(label)]
            if missing is not None:
                return np.full((len(self.groups[g].runs), self.time.size),
                               float(missing))
            raise ValueError(f"label: no output or state named {label!r} in "
                             f"the loop of run {self.groups[g].runs[0]}")
        return self._stack(rows)

    @property
    def states(self):
        """States of every run, (N, nz, nt), when all share one layout."""
        return self._common("state_labels",
                            lambda g: self._outcomes[g].states)

    @property
    def outputs(self):
        """Outputs of every run, (N, nout, nt), when all share one list."""
        return self._common("output_labels", self._group_outputs)

    def _common(self, attr, get):
        labels = {tuple(getattr(g.code, attr)) for g in self.groups}
        if len(labels) > 1:
            raise ValueError(f"{attr}: the runs have loops with different "
                             f"{attr.split('_')[0]}s; use signal() or "
                             f"response(i)")
        parts = [get(g) for g in range(len(self.groups))]
        out = np.empty((len(self),) + parts[0].shape[1:])
        for g, group in enumerate(self.groups):
            out[group.runs] = parts[g]
        return out

    @property
    def state_labels(self):
        """State names, when all runs share one layout."""
        return list(self._common_labels("state_labels"))

    @property
    def output_labels(self):
        """Output names, when all runs share them."""
        return list(self._common_labels("output_labels"))

    def _common_labels(self, attr):
        labels = {tuple(getattr(g.code, attr)) for g in self.groups}
        if len(labels) > 1:
            raise ValueError(f"{attr}: the runs' loops differ")
        return labels.pop()

    def _final(self, label):
        values = self.signal(label)
        return np.array([row[~np.isnan(row)][-1] if np.any(~np.isnan(row))
                         else np.nan for row in values])

    @property
    def final_position_error(self):
        """True distance between robots A and B at the end, (N,).

        From the robots' states (the true posture of a realistic robot A,
        not the measured one); a diverged run gives its value at the last
        output time before its stop (see `diverged`).
        """
        def position(g, robot, axis):
            labels = self.groups[g].code.state_labels
            # the true posture: the states of robot A (measured outputs
            # carry noise)
            for label in (f"robot_{robot}_{axis}_{robot}_true",
                          f"robot_{robot}_{axis}_{robot}"):
                if label in labels:
                    return self._outcomes[g].states[:, labels.index(label)]
            raise ValueError(f"label: the loop of run "
                             f"{self.groups[g].runs[0]} has no state of "
                             f"robot {robot}'s {axis}")

        def last(rows):
            return np.array([row[~np.isnan(row)][-1] for row in rows])

        out = np.empty(len(self))
        for g, group in enumerate(self.groups):
            dx = last(position(g, "b", "x")) - last(position(g, "a", "x"))
            dy = last(position(g, "b", "y")) - last(position(g, "a", "y"))
            out[group.runs] = np.hypot(dx, dy)
        return out

    def final_gains(self, law="mrac"):
        """Return the gains K1 (N, m, n) and K2 (N, m, p) at the end.

        The states the law declares as K1 and K2 (see
        `mrac_control.blocks.gains.gain_blocks`), whatever their names.

        Parameters
        ----------
        law : str, optional
            Name of the adaptive-law block. Default ``'mrac'``.

        Returns
        -------
        K1 : ndarray, (N, m, n)
            The final K1 of each run.
        K2 : ndarray, (N, m, p)
            The final K2 of each run.

        Raises
        ------
        ValueError
            If some runs have no gains of the block `law`.
        """
        declared = gain_blocks(self.groups[0].code.loop).get(law, {})
        if "K1" not in declared or "K2" not in declared:
            raise ValueError(f"controller: runs have no gains of {law!r}")
        out = []
        for which in ("K1", "K2"):
            labels, shape = declared[which]
            final = np.array([self._final(lab) for lab in labels])
            out.append(final.T.reshape((len(self),) + shape))
        return out[0], out[1]

    def divergence(self, i):
        """Return the `DivergenceError` of run `i`, or None.

        Parameters
        ----------
        i : int
            Index of the run.

        Returns
        -------
        DivergenceError or None
            Why and when run `i` stopped; None if it reached the horizon.
            A stop of a robot whose wheels were saturated is restated as
            windup (``reason='windup'``), as by `twr.simulate`.
        """
        g, k = self._where[i]
        outcome, code = self._outcomes[g], self.groups[g].code
        status = int(outcome.status[k])
        if status == 0:
            return None
        error = outcome.error(k, code.state_labels + code.output_labels,
                              f"run {i}", float(self.time[0]))
        wheels = wheel_limits(self.scenarios[i])
        if wheels is None or wheels.max_wheel_speed is None:
            return error
        error.response = self._run(i, None)
        return windup_error(error, wheels)

    def response(self, i):
        """Return run `i` as a `mrac_control.SimulationResponse`.

        It has the signal, state and input names of `twr.simulate`'s
        response; a diverged run ends at its stop time, as
        ``twr.simulate(..., on_divergence='flag')``'s does, with its
        ``divergence``.

        Parameters
        ----------
        i : int
            Index of the run (negative counts from the end).

        Returns
        -------
        SimulationResponse
            The run, with ``scenario``, ``diverged``, ``divergence``,
            ``nfev`` and ``engine`` (``'compiled'`` or ``'generated'``).

        Raises
        ------
        ValueError
            If `i` is not a run index.
        """
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) \
                or not -len(self) <= i < len(self):
            raise ValueError(f"i: expected a run index in [0, {len(self)}), "
                             f"got {i!r}")
        i = int(i) % len(self)
        return self._run(i, self.divergence(i))

    def _run(self, i, divergence):
        """Run `i` as a `SimulationResponse` with this divergence."""
        g, k = self._where[i]
        group, outcome = self.groups[g], self._outcomes[g]
        keep = ~np.isnan(outcome.states[k]).any(axis=0)
        return SimulationResponse(
            self.time[keep], self._group_outputs(g)[k][:, keep],
            outcome.states[k][:, keep], group.table[k][:, keep],
            output_labels=group.code.output_labels,
            state_labels=group.code.state_labels,
            input_labels=group.code.input_labels, sysname="twr_loop",
            title=f"Batch run {i} ({self.controllers[i]})", return_x=True,
            scenario=self.scenarios[i], divergence=divergence,
            nfev=self.nfev[i], engine=self.engine[i],
            extra={"gains": gain_blocks(group.code.loop)})

    def metrics(self, band=0.05):
        """Return `metrics_from_arrays` of every run, a list of dicts.

        A diverged run's metrics are those of its response up to the
        stop (see `diverged`).

        Parameters
        ----------
        band : float, optional
            Settling band of the position error (m). Default 0.05.

        Returns
        -------
        list of dict
            The metrics of each run, keys
            `mrac_control.twr.metrics.tracking.METRIC_NAMES`.
        """
        rows = []
        for i in range(len(self)):
            g, k = self._where[i]
            code = self.groups[g].code
            outputs = self._group_outputs(g)[k]
            keep = ~np.isnan(self._outcomes[g].states[k]).any(axis=0)
            picks = [outputs[code.output_labels.index(name)][keep]
                     for name in METRIC_SIGNALS]
            rows.append(metrics_from_arrays(self.time[keep], *picks,
                                            band=band))
        return rows
