"""Schedules: nightly refresh of the weather memory (contexts follow the growing record)."""

import dagster as dg

from pipelines.jobs import weather_ccll_job

nightly_weather_ccll = dg.ScheduleDefinition(
    name="nightly_weather_ccll",
    job=weather_ccll_job,
    cron_schedule="30 1 * * *",
    execution_timezone="Asia/Tehran",
    default_status=dg.DefaultScheduleStatus.STOPPED,
)

ALL_SCHEDULES = [nightly_weather_ccll]
