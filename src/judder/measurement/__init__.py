"""Measured runs: load a test file through a channel map (``load``, ``channel_map``), line it up with a
simulation (``align``) and compare them channel by channel (``compare``, ``report``); ``judder compare``
(``cli``) drives the lot. The method and the scores: docs/analysis.md, "Measured runs"."""

from judder.measurement.channel_map import ChannelMap, load_channel_map
from judder.measurement.load import load_measurement, read_raw

__all__ = ["ChannelMap", "load_channel_map", "load_measurement", "read_raw"]
