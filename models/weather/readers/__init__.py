"""Weather readers: each takes a path (plain or .gz) and returns the normalized frame of
``models.weather.schema`` (plus documented extra columns)."""

from models.weather.readers.meteomanz import (SYNOP_EXTRA, read_meteomanz_raw,
                                              read_meteomanz_synop)

__all__ = ["read_meteomanz_synop", "read_meteomanz_raw", "SYNOP_EXTRA"]
from models.weather.readers.owm import (OWM_EXTRA, detect_units, read_owm_bulk_csv,  # noqa: E402
                                        read_owm_json)

__all__ += ["read_owm_bulk_csv", "read_owm_json", "detect_units", "OWM_EXTRA"]
from models.weather.readers.epw import EPW_EXTRA, read_epw, read_epw_location  # noqa: E402

__all__ += ["read_epw", "read_epw_location", "EPW_EXTRA"]
from models.weather.readers.dispatch import FORMATS, detect_format, read_weather  # noqa: E402

__all__ += ["read_weather", "detect_format", "FORMATS"]
