# barn-twin instance: CLI runs (barntwin run) and UI runs (make ui) share this history.
# Run/event storage, artefacts and compute logs default to this folder ($DAGSTER_HOME).
telemetry:
  enabled: false
concurrency:
  pools:
    # every pool defaults to one slot, counted per run: the run queue (UI, schedules, sensors)
    # starts one run holding KStore writers (pool "kstore_writer") at a time. Per-step claims
    # (granularity op) can strand a step forever on SQLite storage when a slot is freed between
    # another run's check and its enqueue, so they are not used; within a run the executor is in
    # process, and concurrent CLI runs are serialised by the KStore's own file lock.
    granularity: run
    default_limit: 1
# the daemon marks runs whose worker process died as failed (their pool slots are then freed);
# the CLI does the same for its own in-process runs (pipelines/runner.py, reap_dead_cli_runs)
run_monitoring:
  enabled: true
  poll_interval_seconds: 60
