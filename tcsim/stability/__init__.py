"""Running stability of a vehicle on its track: the linear eigen-analysis of the tangent on a
straight (:mod:`tcsim.stability.linear`), the nonlinear scan of the motion left after a
disturbance, on a straight and in an arc (:mod:`tcsim.stability.nonlinear`), and their table,
figures and critical speeds (:mod:`tcsim.stability.table`, :mod:`tcsim.stability.figures`).
The command line is ``tcsim stability`` (``python -m tcsim.stability`` is the same)."""

from tcsim.stability.figures import bifurcation_figure, root_locus_figure
from tcsim.stability.linear import (
    HUNTING_MAX_FREQUENCY,
    STRAIGHT_LENGTH,
    WHEELSET_SHARE_MIN,
    Linearization,
    Mode,
    dopri5_step_limit,
    free_wheelsets,
    hunting,
    klingel_frequency,
    lateral_modes,
    linear_critical_speed,
    linear_scan,
    straight_route,
)
from tcsim.stability.nonlinear import (
    CYCLES,
    LARGE_DISTURBANCE,
    RUN_LENGTH,
    SMALL_DISTURBANCE,
    WINDOW,
    Arc,
    Motion,
    arc_series,
    disturbed_run,
    nonlinear_critical_speed,
    sustained_motion,
)
from tcsim.stability.table import (
    COLUMNS,
    LINEAR_STEP_KMH,
    critical_speed_text,
    stability_table,
    write_results,
)

__all__ = [
    "HUNTING_MAX_FREQUENCY", "STRAIGHT_LENGTH", "WHEELSET_SHARE_MIN", "Linearization", "Mode",
    "dopri5_step_limit", "free_wheelsets", "hunting", "klingel_frequency", "lateral_modes",
    "linear_critical_speed", "linear_scan", "straight_route", "CYCLES", "LARGE_DISTURBANCE",
    "RUN_LENGTH", "SMALL_DISTURBANCE", "WINDOW", "Arc", "Motion", "arc_series",
    "disturbed_run", "nonlinear_critical_speed", "sustained_motion", "COLUMNS",
    "LINEAR_STEP_KMH", "critical_speed_text", "stability_table", "write_results",
    "bifurcation_figure", "root_locus_figure",
]
