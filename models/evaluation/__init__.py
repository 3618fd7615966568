"""Evaluation of baselines B0-B3 and the B3 ablations on identical weather (issue 8).

metrics (one definition each, barn-physics-and-metrics.md 5.3), windows (BOPTEST-style named
14-day periods), scenarios (configs and the runner), table (one row per scenario), paper (the
source paper's figures and whether its definitions match ours), figures (PNG), report (Markdown).
docs/metrics.md documents every formula.
"""
