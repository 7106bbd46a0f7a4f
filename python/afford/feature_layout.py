"""Moved to afford.perception.feature_layout; importable from here for one more release, with a DeprecationWarning."""

from afford._moved import moved_module

moved_module(__name__, "afford.perception.feature_layout")
