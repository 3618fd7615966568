"""Stage fingerprints: what the weekly retraining compares to skip stages whose inputs did not change.

weather stage = weather files (sha256) + site/weather/CCLL settings + code version;
episode stage = herd config file + episode settings + code version.
"""

import hashlib
import json

from warehouse.lineage import code_version, fingerprint_file


def _h(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def stage_fingerprints(settings) -> dict[str, str]:
    """{'weather': fp, 'episode': fp} for the current files, settings and code."""
    from assets.weather import weather_files

    files = [fingerprint_file(f)["sha256"] for f in weather_files(settings)]
    cfg = settings.model_dump(mode="json")
    weather = _h([files, cfg["site"], cfg["weather"], cfg["ccll"], code_version()])
    herd = fingerprint_file(settings.resolve(settings.episode.herd_config))["sha256"]
    episode = _h([weather, herd, cfg["episode"], code_version()])
    return {"weather": weather, "episode": episode}
