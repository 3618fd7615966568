# barn-twin default run: the closed 120-head Holstein bull barn near Qazvin, Iran.
# Relative paths resolve against the project root. Every key is validated (models/config.py).
site:
  name: Qazvin
  lat_deg: 36.27
  lon_deg: 50.0
  altitude_m: 1280.0
  timezone: Asia/Tehran

weather:
  # Embedded default: the real Qazvin SYNOP record, WMO 40731, 3-hourly, 2015-01-01..2024-05-30
  # (see data/weather/PROVENANCE.md).
  paths: [data/weather/qazvin_40731_synop_3h_2015-2024.csv.gz]
  format: auto
  start: null
  end: null
  max_interp_gap_h: 3.0
  min_obs_backed_frac: 0.8

ccll:
  n_contexts: 12
  features: [tmean_c, rh_mean_pct, wind_mean_ms]
  seed: 0

storage:
  kstore_path: var/kstore.duckdb
  artefact_dir: var/artefacts
