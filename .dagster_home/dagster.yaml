# barn-twin instance: CLI runs (barntwin run) and UI runs (make ui) share this history.
# Run/event storage, artefacts and compute logs default to this folder ($DAGSTER_HOME).
telemetry:
  enabled: false
concurrency:
  pools:
    # every pool defaults to one slot: the KStore writers (pool "kstore_writer") never overlap
    default_limit: 1
