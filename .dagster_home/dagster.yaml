# barn-twin instance: CLI runs (barntwin run) and UI runs (make ui) share this history.
# Run/event storage, artefacts and compute logs default to this folder ($DAGSTER_HOME).
telemetry:
  enabled: false
concurrency:
  pools:
    # every pool defaults to one slot: the KStore writers (pool "kstore_writer") never overlap
    default_limit: 1
# the daemon marks runs whose worker process died as failed (their pool slots are then freed);
# the CLI does the same for its own in-process runs (pipelines/runner.py, reap_dead_cli_runs)
run_monitoring:
  enabled: true
  poll_interval_seconds: 60
