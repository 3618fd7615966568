"""Weather readers: each takes a path (plain or .gz) and returns the normalized frame of
``models.weather.schema`` followed by documented extra columns (``*_EXTRA``).
``read_weather`` picks the reader from the file content."""

from models.weather.readers.dispatch import FORMATS, detect_format, read_weather
from models.weather.readers.epw import EPW_EXTRA, read_epw, read_epw_location
from models.weather.readers.meteomanz import SYNOP_EXTRA, read_meteomanz_raw, read_meteomanz_synop
from models.weather.readers.normalized import NORMALIZED_EXTRA, read_normalized_csv
from models.weather.readers.owm import OWM_EXTRA, detect_units, read_owm_bulk_csv, read_owm_json

__all__ = [
           "EPW_EXTRA",
           "FORMATS",
           "NORMALIZED_EXTRA",
           "OWM_EXTRA",
           "SYNOP_EXTRA",
           "detect_format",
           "detect_units",
           "read_epw",
           "read_epw_location",
           "read_meteomanz_raw",
           "read_meteomanz_synop",
           "read_normalized_csv",
           "read_owm_bulk_csv",
           "read_owm_json",
           "read_weather",
]
