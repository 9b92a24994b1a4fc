"""Studies of the robot application: comparison, sample time, uncertainty.

- `compare`, `run_comparison`, `comparison_table`, `markdown_table` and
  the overlays -- controllers against each other on scenarios;
- `sample_time_study` -- digital controllers against their sample time;
- `uncertainty_study` on `uncertainty_grid` or `dynamic_grid` -- the
  controllers on robots that differ from the design, one by one or on
  ``simulate_batch`` (``engine='auto'``), with its table and figure.

The Husky studies need pybullet: `mrac_control.twr.studies.husky` and
`mrac_control.twr.studies.husky_study`.
"""

from .comparison import compare as compare
from .comparison import comparison_table as comparison_table
from .comparison import markdown_table as markdown_table
from .comparison import plot_error_overlay as plot_error_overlay
from .comparison import plot_path_overlay as plot_path_overlay
from .comparison import run_comparison as run_comparison
from .sample_time import plot_sample_time_study as plot_sample_time_study
from .sample_time import sample_time_study as sample_time_study
from .uncertainty import dynamic_grid as dynamic_grid
from .uncertainty import plot_uncertainty_study as plot_uncertainty_study
from .uncertainty import uncertainty_grid as uncertainty_grid
from .uncertainty import uncertainty_study as uncertainty_study
from .uncertainty import uncertainty_table as uncertainty_table

__all__ = ["compare", "run_comparison", "comparison_table", "markdown_table",
           "plot_path_overlay", "plot_error_overlay", "sample_time_study",
           "plot_sample_time_study", "uncertainty_grid", "dynamic_grid",
           "uncertainty_study", "uncertainty_table", "plot_uncertainty_study"]
