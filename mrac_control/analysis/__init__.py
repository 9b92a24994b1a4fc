"""Analysis and presentation of tracking responses (layer 5).

Signals, metrics, summaries and the figures of the paper; the
sample-time study of digital controllers (`sample_time_study`).
"""

from ..twr.studies.comparison import DEFAULT_CONTROLLERS as DEFAULT_CONTROLLERS
from ..twr.studies.comparison import DEFAULT_SCENARIOS as DEFAULT_SCENARIOS
from ..twr.studies.comparison import TABLE_COLUMNS as TABLE_COLUMNS
from ..twr.studies.comparison import compare as compare
from ..twr.studies.comparison import comparison_table as comparison_table
from ..twr.studies.comparison import markdown_table as markdown_table
from ..twr.studies.comparison import plot_error_overlay as plot_error_overlay
from ..twr.studies.comparison import plot_path_overlay as plot_path_overlay
from ..twr.studies.comparison import run_comparison as run_comparison
from ..sim.diagram import Connection as Connection
from ..sim.diagram import connection_table as connection_table
from ..sim.diagram import draw_block_diagram as draw_block_diagram
from ..twr.metrics.tracking import METRIC_NAMES as METRIC_NAMES
from ..twr.metrics.tracking import metrics_from_arrays as metrics_from_arrays
from ..twr.metrics.tracking import settling_time as settling_time
from ..twr.metrics.tracking import tracking_metrics as tracking_metrics
from ..twr.plots.responses import plot_gains as plot_gains
from ..twr.plots.responses import plot_paths as plot_paths
from ..twr.plots.responses import plot_postures as plot_postures
from ..twr.plots.robot import plot_robot_paths as plot_robot_paths
from ..twr.plots.robot import plot_wheel_speeds as plot_wheel_speeds
from ..twr.studies.sample_time import DEFAULT_SAMPLE_TIMES as DEFAULT_SAMPLE_TIMES
from ..twr.studies.sample_time import SampleTimeStudy as SampleTimeStudy
from ..twr.studies.sample_time import plot_sample_time_study as plot_sample_time_study
from ..twr.studies.sample_time import sample_time_study as sample_time_study
from ..twr.metrics.signals import heading_error as heading_error
from ..twr.metrics.signals import position_error as position_error
from ..twr.metrics.signals import signal as signal
from ..twr.metrics.summary import tracking_summary as tracking_summary
from ..twr.metrics.true_error import tracking_error_stats as tracking_error_stats
from ..twr.metrics.true_error import true_position_error as true_position_error
from ..twr.studies.uncertainty import STUDY_CONTROLLERS as STUDY_CONTROLLERS
from ..twr.studies.uncertainty import dynamic_grid as dynamic_grid
from ..twr.studies.uncertainty import plot_uncertainty_study as plot_uncertainty_study
from ..twr.studies.uncertainty import uncertainty_grid as uncertainty_grid
from ..twr.studies.uncertainty import uncertainty_study as uncertainty_study
from ..twr.studies.uncertainty import uncertainty_table as uncertainty_table

__all__ = ["settling_time", "plot_gains", "plot_paths", "plot_postures",
           "heading_error", "position_error", "signal", "tracking_summary",
           "DEFAULT_CONTROLLERS", "DEFAULT_SCENARIOS", "TABLE_COLUMNS",
           "compare", "comparison_table", "markdown_table",
           "plot_error_overlay", "plot_path_overlay", "run_comparison",
           "METRIC_NAMES", "metrics_from_arrays", "tracking_metrics",
           "Connection", "connection_table", "draw_block_diagram",
           "plot_robot_paths", "plot_wheel_speeds", "tracking_error_stats",
           "true_position_error", "DEFAULT_SAMPLE_TIMES", "SampleTimeStudy",
           "plot_sample_time_study", "sample_time_study",
           "STUDY_CONTROLLERS", "plot_uncertainty_study", "uncertainty_grid",
           "dynamic_grid",
           "uncertainty_study", "uncertainty_table"]
