"""Signals and metrics of tracking responses.

A response's signals by name (`signal`, the position and heading
errors), its tracking metrics (integrals of the error, RMS, settling
time, effort, peaks; the batch path computes the same ones from arrays
with ``tracking.metrics_from_arrays``), a one-line summary, and the error of the true (not the
measured) robot posture.
"""

from .signals import heading_error as heading_error
from .signals import position_error as position_error
from .signals import signal as signal
from .tracking import settling_time as settling_time
from .tracking import tracking_metrics as tracking_metrics
from .summary import tracking_summary as tracking_summary
from .true_error import tracking_error_stats as tracking_error_stats
from .true_error import true_position_error as true_position_error

__all__ = ["signal", "position_error", "heading_error", "tracking_metrics",
           "settling_time", "tracking_summary", "true_position_error",
           "tracking_error_stats"]
