"""Demonstrations in, runs out: CSV, NPZ, ROS 1 and ROS 2 bags (sqlite3, MCAP) and MCAP export.

Load a demonstration (:func:`load_csv`, :func:`load_npz`, :func:`load_bag`,
:func:`load_bag_pair`, or :func:`load_demonstration` by file type), prepare it
(:func:`resample`, :func:`smooth`, :func:`trim`) and hand ``(demo.T, demo.Y)`` to
:meth:`comotion.dmp.DMP.imitate` (or use :func:`imitate_demonstration`). Export a run
(channel name -> ``(T, values, kind)``) with :func:`write_run_mcap` or :func:`write_run_csv`
(or stream it with :class:`McapRunWriter`; :func:`verify_mcap` checks an MCAP file's CRCs);
:func:`rollout_run`, :func:`epochs_run`, :func:`trial_run` and :func:`loop_run` build runs from a
DMP rollout, ILC epochs, a K trial and the robot loop's log.
"""

from ._bags import MESSAGE_TYPES, load_bag, load_bag_pair
from ._demonstration import (
    SMOOTHING_METHODS,
    Demonstration,
    DemonstrationPair,
    interpolate,
    resample,
    smooth,
    trim,
)
from ._export import (
    CHANNEL_KINDS,
    MESSAGE_OF_KIND,
    Run,
    epochs_run,
    rollout_run,
    write_run_csv,
    write_run_mcap,
)
from ._mcap import McapRunWriter, verify_mcap
from ._runs import loop_run, trial_run
from ._show import plot_skill, skill_summary
from ._skill import (
    Imitation,
    imitate_demonstration,
    imitate_with_report,
    is_pose,
    load_demonstration,
)
from ._tables import (
    MAX_DEMONSTRATION_BYTES,
    MAX_DEMONSTRATION_ROWS,
    UNITS,
    load_csv,
    load_npz,
    to_si,
)

__all__ = [
    "CHANNEL_KINDS",
    "MAX_DEMONSTRATION_BYTES",
    "MAX_DEMONSTRATION_ROWS",
    "MESSAGE_OF_KIND",
    "MESSAGE_TYPES",
    "SMOOTHING_METHODS",
    "UNITS",
    "Demonstration",
    "DemonstrationPair",
    "Imitation",
    "McapRunWriter",
    "Run",
    "epochs_run",
    "imitate_demonstration",
    "imitate_with_report",
    "interpolate",
    "is_pose",
    "load_bag",
    "load_bag_pair",
    "load_csv",
    "load_demonstration",
    "load_npz",
    "loop_run",
    "plot_skill",
    "resample",
    "rollout_run",
    "skill_summary",
    "smooth",
    "to_si",
    "trial_run",
    "trim",
    "verify_mcap",
    "write_run_csv",
    "write_run_mcap",
]
