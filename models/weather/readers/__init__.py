"""Weather readers: each takes a path (plain or .gz) and returns the normalized frame of
``models.weather.schema`` followed by documented extra columns (``*_EXTRA``).
``read_weather`` picks the reader from the file content."""

from models.weather.readers.dispatch import FORMATS, detect_format, read_weather
from models.weather.readers.epw import EPW_EXTRA, read_epw, read_epw_location
from models.weather.readers.meteomanz import SYNOP_EXTRA, read_meteomanz_raw, read_meteomanz_synop
from models.weather.readers.normalized import NORMALIZED_EXTRA, read_normalized_csv
from models.weather.readers.owm import OWM_EXTRA, detect_units, read_owm_bulk_csv, read_owm_json

__all__ = ["read_weather", "detect_format", "FORMATS",
           "read_meteomanz_synop", "read_meteomanz_raw", "SYNOP_EXTRA",
           "read_owm_bulk_csv", "read_owm_json", "detect_units", "OWM_EXTRA",
           "read_epw", "read_epw_location", "EPW_EXTRA",
           "read_normalized_csv", "NORMALIZED_EXTRA"]
