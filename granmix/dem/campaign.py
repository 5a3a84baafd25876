"""DEM campaigns (the facade of :mod:`.plan`, :mod:`.runner`, :mod:`.logs` and :mod:`.records`).

Kept so that ``from granmix.dem.campaign import run_campaign`` goes on working; new code imports
from the module that owns the name.
"""

from .plan import (
    write_text_atomic,
    previous_wall_time,
    write_json_atomic,
    DEFAULT_GRIDS,
    measure_strain,
    default_points,
    point_cost,
    plan_campaign,
    load_plan,
    result_path,
    read_result,
    campaign_status,
)
from .runner import (
    STOP_FILE,
    INSTALL_HINT,
    LammpsNotFound,
    lammps_binary,
    lammps_version,
    run_point,
    rereduce_campaign,
    run_campaign,
    stop_campaign,
)
from .logs import segments_done, progress_text, transient_segments_done, point_progress, merged_series, loop_time
from .records import machine_time_s, point_to_record

__all__ = [
    "write_text_atomic",
    "previous_wall_time",
    "write_json_atomic",
    "DEFAULT_GRIDS",
    "measure_strain",
    "default_points",
    "point_cost",
    "plan_campaign",
    "load_plan",
    "result_path",
    "read_result",
    "campaign_status",
    "STOP_FILE",
    "INSTALL_HINT",
    "LammpsNotFound",
    "lammps_binary",
    "lammps_version",
    "run_point",
    "rereduce_campaign",
    "run_campaign",
    "stop_campaign",
    "segments_done",
    "progress_text",
    "transient_segments_done",
    "point_progress",
    "merged_series",
    "loop_time",
    "machine_time_s",
    "point_to_record",
]
