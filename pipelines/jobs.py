"""Asset jobs: the main job (everything), the retraining chain, the weather/CCLL refresh."""

import dagster as dg

main_job = dg.define_asset_job("main_job", selection=dg.AssetSelection.all(), description="the whole twin")
retrain_job = dg.define_asset_job(
    "retrain_job", selection="*setd_package",
    description="weather -> CCLL -> SARG -> episode (-> package), the weekly retraining",
)
weather_ccll_job = dg.define_asset_job(
    "weather_ccll_job", selection="*ccll_daily", description="weather chain and CCLL climate contexts"
)

ALL_JOBS = [main_job, retrain_job, weather_ccll_job]
