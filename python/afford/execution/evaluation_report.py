"""Moved to afford.report.evaluation (reports report; execution runs): its names are importable
from here for one more release, with a DeprecationWarning."""

from afford._moved import moved

#: The names moved to afford.report.evaluation.
_MOVED = ("TITLES", "save_room", "evaluation_table", "tuning_table")
__getattr__ = moved(__name__, dict.fromkeys(_MOVED, "afford.report.evaluation"))
