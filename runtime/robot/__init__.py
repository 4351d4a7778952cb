"""The virtual dual-arm robot of the paper (section 4): the host beside the controller net.

* :mod:`~pnl.runtime.robot.geometry`  the workspace, arms and feeders, in 10-pixel steps
* :mod:`~pnl.runtime.robot.components` the seeded component-list generator and its CSV files
* :mod:`~pnl.runtime.robot.checker`   the independent geometric collision checker
* :mod:`~pnl.runtime.robot.host`      :class:`RobotHost`: file reading, positions, the small
  pure guards and the small actions the robot nets call
* :mod:`~pnl.runtime.robot.strategy`  component orderings and the arm assignment of Robot 4
* :mod:`~pnl.runtime.robot.run`       :func:`run_robot`: one run of a robot net, measured
* :mod:`~pnl.runtime.robot.experiment` declared experiments (TOML): robots, lists, seeds, grid
* :mod:`~pnl.runtime.robot.settings`  the host settings and model parameters a grid can vary
* :mod:`~pnl.runtime.robot.sweep`     the runs, their keys and store, in process or on Dask
* :mod:`~pnl.runtime.robot.stats`     mean, SD and 95 % interval per grid point
* :mod:`~pnl.runtime.robot.report`    table, CSV, JSON and chart;
  :mod:`~pnl.runtime.robot.progress` the progress bar
* :mod:`~pnl.runtime.robot.facade`    experiments from Python: load (with the caller's
  front end), run, write the outputs
* :mod:`~pnl.runtime.robot.view`      the workspace a run's page draws, step by step
* :mod:`~pnl.runtime.robot.pages`     the pages of a sweep's runs (drawn by the caller's
  page maker) and their index
* ``robot_host.c``                    the same robot in C, host of the generated controllers

This package consumes a :class:`~pnl.ir.Net`; it never imports the front end or the
compiler (``docs/architecture.md``, the robot application).
"""

from __future__ import annotations

from pnl.runtime.robot.checker import CheckReport, check_states
from pnl.runtime.robot.components import Component, generate, read_csv, write_csv
from pnl.runtime.robot.geometry import GEOMETRY, Geometry
from pnl.runtime.robot.host import RobotError, RobotHost
from pnl.runtime.robot.run import RobotResult, run_robot

__all__ = [
    "GEOMETRY",
    "CheckReport",
    "Component",
    "Geometry",
    "RobotError",
    "RobotHost",
    "RobotResult",
    "check_states",
    "generate",
    "read_csv",
    "run_robot",
    "write_csv",
]
