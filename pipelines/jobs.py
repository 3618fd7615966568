"""Named jobs: the main job (the unpartitioned graph), the retraining chain, the weather/CCLL
refresh, and the study jobs that run one site or one scenario run per partition.

The unpartitioned jobs (and the UI's ad hoc asset runs) execute in process (Definitions'
executor): their writers share the one KStore (one writer at a time), so a process per step would
buy no parallelism and cost a code import per step."""

import dagster as dg
from dagster_celery import celery_executor

from assets.studies import scenario_run, site_weather, sweep_result

STUDY_ASSETS = dg.AssetSelection.assets(site_weather, scenario_run, sweep_result)

main_job = dg.define_asset_job(
    "main_job", selection=dg.AssetSelection.all() - STUDY_ASSETS,
    description="The whole twin: weather -> CCLL -> SARG -> episode -> package -> evaluation (the "
                "evaluation's scenario runs are scenario_run partitions, run before it).")
retrain_job = dg.define_asset_job(
    "retrain_job", selection="*setd_package",
    description="The weekly retraining: weather -> CCLL -> SARG -> episode -> SETD package.",
)
weather_ccll_job = dg.define_asset_job(
    "weather_ccll_job", selection="*ccll_daily",
    description="The weather chain (read, clean, sync, 5 min, daily) and the CCLL climate contexts."
)
# the study jobs take either local executor from the run config (pipelines/studies.py): `barntwin
# sweep --executor multiprocess` runs each partition's step in a process of its own, `pool` in
# the worker process that launched the run
site_weather_job = dg.define_asset_job(
    "site_weather_job", selection=[site_weather],
    executor_def=dg.multi_or_in_process_executor,
    description="The weather chain of one study site (partition = site).")
scenario_run_job = dg.define_asset_job(
    "scenario_run_job", selection=[scenario_run],
    executor_def=dg.multi_or_in_process_executor,
    description="One scenario run of a study (partition = site x run).")
site_weather_celery_job = dg.define_asset_job(
    "site_weather_celery_job", selection=[site_weather],
    executor_def=celery_executor, description="site_weather_job with its step on a Celery worker.")
scenario_run_celery_job = dg.define_asset_job(
    "scenario_run_celery_job", selection=[scenario_run],
    executor_def=celery_executor, description="scenario_run_job with its step on a Celery worker.")
sweep_result_job = dg.define_asset_job(
    "sweep_result_job", selection=[sweep_result],
    description="Aggregate every completed scenario run into the KStore table sweep_result.")

ALL_JOBS = [main_job, retrain_job, weather_ccll_job, site_weather_job, scenario_run_job, site_weather_celery_job,
            scenario_run_celery_job, sweep_result_job]
