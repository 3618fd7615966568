"""Thin Dagster assets and checks; the logic lives in models/ and warehouse/."""

from assets.ccll import ccll_contexts, ccll_daily
from assets.checks import ALL_CHECKS
from assets.weather import raw_weather, weather_5min, weather_clean, weather_daily, weather_synced

ALL_ASSETS = [raw_weather, weather_clean, weather_synced, weather_5min, weather_daily, ccll_contexts, ccll_daily]

__all__ = ["ALL_ASSETS", "ALL_CHECKS"]
