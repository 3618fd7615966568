"""Asset jobs: the main job (everything) and the weather/CCLL refresh."""

import dagster as dg

main_job = dg.define_asset_job("main_job", selection=dg.AssetSelection.all(), description="the whole twin")
weather_ccll_job = dg.define_asset_job(
    "weather_ccll_job", selection="*ccll_daily", description="weather chain and CCLL climate contexts"
)

ALL_JOBS = [main_job, weather_ccll_job]
