"""Bringing up one run of the graph: its parameters, node processes, private domains, the
launcher and its command line, the launch file and configs."""

__all__ = ["launcher", "graph_params", "processes", "domains", "run_graph"]
