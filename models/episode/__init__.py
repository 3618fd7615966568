"""The coupled single-episode loop (climate control every 5 min, growth and guidance daily).

Public API (docs/episode.md): EpisodeConfig, EpisodeResult, run_episode; coupling checks in
models.episode.checks.
"""

from models.episode.config import EpisodeConfig
from models.episode.loop import EpisodeResult, default_growth, run_episode

__all__ = ["EpisodeConfig", "EpisodeResult", "default_growth", "run_episode"]
