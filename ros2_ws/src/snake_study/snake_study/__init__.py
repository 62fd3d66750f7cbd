"""The study beyond single runs, without ROS: sweeps (sec V.D), Pareto fronts, the
multi-objective search and lifting-pattern optimisation (sec VI), the reports and figures
generated from their tables, and the command-line tools (cli)."""

__all__ = [
    "sweep",
    "sweep_table",
    "pareto",
    "fronts",
    "report",
    "reading_report",
    "where_we_differ",
    "energy_readings",
    "optimize",
    "samplers",
    "hypervolume",
    "optimize_tables",
    "optimize_plots",
    "optimize_report",
    "plots",
    "cli",
]
