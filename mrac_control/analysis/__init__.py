"""Analysis and presentation of tracking responses (layer 5).

Signals, metrics, summaries and the figures of the paper; the
sample-time study of digital controllers (`sample_time_study`).
"""

from .comparison import DEFAULT_CONTROLLERS as DEFAULT_CONTROLLERS
from .comparison import DEFAULT_SCENARIOS as DEFAULT_SCENARIOS
from .comparison import TABLE_COLUMNS as TABLE_COLUMNS
from .comparison import compare as compare
from .comparison import comparison_table as comparison_table
from .comparison import markdown_table as markdown_table
from .comparison import plot_error_overlay as plot_error_overlay
from .comparison import plot_path_overlay as plot_path_overlay
from .comparison import run_comparison as run_comparison
from ..sim.diagram import Connection as Connection
from ..sim.diagram import connection_table as connection_table
from ..sim.diagram import draw_block_diagram as draw_block_diagram
from .metrics import METRIC_NAMES as METRIC_NAMES
from .metrics import metrics_from_arrays as metrics_from_arrays
from .metrics import settling_time as settling_time
from .metrics import tracking_metrics as tracking_metrics
from .plots import plot_gains as plot_gains
from .plots import plot_paths as plot_paths
from .plots import plot_postures as plot_postures
from .robot_plots import plot_robot_paths as plot_robot_paths
from .robot_plots import plot_wheel_speeds as plot_wheel_speeds
from .sample_time import DEFAULT_SAMPLE_TIMES as DEFAULT_SAMPLE_TIMES
from .sample_time import SampleTimeStudy as SampleTimeStudy
from .sample_time import plot_sample_time_study as plot_sample_time_study
from .sample_time import sample_time_study as sample_time_study
from .signals import heading_error as heading_error
from .signals import position_error as position_error
from .signals import signal as signal
from .summary import tracking_summary as tracking_summary
from .true_error import tracking_error_stats as tracking_error_stats
from .true_error import true_position_error as true_position_error
from .uncertainty import STUDY_CONTROLLERS as STUDY_CONTROLLERS
from .uncertainty import dynamic_grid as dynamic_grid
from .uncertainty import plot_uncertainty_study as plot_uncertainty_study
from .uncertainty import uncertainty_grid as uncertainty_grid
from .uncertainty import uncertainty_study as uncertainty_study
from .uncertainty import uncertainty_table as uncertainty_table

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
