"""Moved to afford.pictures.figures; importable from here for one more release, with a DeprecationWarning."""

from afford._moved import moved_module

moved_module(__name__, "afford.pictures.figures")
