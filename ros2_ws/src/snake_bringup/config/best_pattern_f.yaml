# The best lifting pattern found for environment (f) (c_xo 0.1, c_yo 0.5 s/m): the pattern on the
# front nearest the middle speed, docs/optimization.md ("k_phi 0.825, direction off, phase
# 0.106 rad, windows 1, alpha 0.882 rad, omega 8.31 rad/s"; direction off reads the phase
# modulo pi, so 0.106 there is 0.106 + pi here). Its exact row: trial 157 of
#   python -m snake_study.cli.optimize --gait pattern --env f --method optuna \
#       --budget 300 --seed 0 --out DIR/pattern-f-optuna-0.csv
# (as scripts/optimize.sh runs it; case_id c3fecf811b7f44c9), offline at 2.1 periods:
# speed 0.274415 m/s, efficiency 0.0384180 m/J.
#
# Through the four-node graph, recorded to a bag:
#   python -m snake_bringup.launcher --settings best_pattern_f.yaml --run-dir runs/best-f
# Keys are the launcher's long options (cli/run_graph.py); options on the command line win.
gait: sinus_lifting          # the direction test off
env: f
alpha: 0.8820572494314228    # [rad]
omega: 8.307178222726218     # [rad/s]
k_phi: 0.8249778530072209    # grounding threshold factor
lift_phase: 3.247939522774049  # phase offset delta of the lifting wave [rad]
lift_windows: 1              # lifting windows per curvature wave
