"""The study beyond single runs: sweeps (sec V.D), Pareto fronts, the multi-objective search and
lifting-pattern optimisation (sec VI), and the reports generated from their tables."""
