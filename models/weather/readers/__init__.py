"""Weather readers: each takes a path (plain or .gz) and returns the normalized frame of
``models.weather.schema`` (plus documented extra columns)."""

from models.weather.readers.meteomanz import (SYNOP_EXTRA, read_meteomanz_raw,
                                              read_meteomanz_synop)

__all__ = ["read_meteomanz_synop", "read_meteomanz_raw", "SYNOP_EXTRA"]
