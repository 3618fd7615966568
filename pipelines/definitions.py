"""The one Dagster ``Definitions`` of barn-twin (workspace.yaml points here)."""

from __future__ import annotations

import os

import dagster as dg

from assets import ALL_ASSETS, ALL_CHECKS
from pipelines.io_managers import ArtefactIOManager
from pipelines.jobs import ALL_JOBS
from pipelines.resources import TwinResource
from pipelines.schedules import ALL_SCHEDULES
from pipelines.sensors import ALL_SENSORS


def build_resources(config_path: str = "", overrides_json: str = "{}") -> dict:
    """The resources of a run; the CLI passes its --config/--weather/--kstore here."""
    return {
        "twin": TwinResource(config_path=config_path, overrides_json=overrides_json),
        "io_manager": ArtefactIOManager(config_path=config_path, overrides_json=overrides_json),
    }


defs = dg.Definitions(
    assets=ALL_ASSETS,
    asset_checks=ALL_CHECKS,
    jobs=ALL_JOBS,
    schedules=ALL_SCHEDULES,
    sensors=ALL_SENSORS,
    resources=build_resources(os.environ.get("BARNTWIN_CONFIG", "")),
)
