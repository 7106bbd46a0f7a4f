"""Perception in Python, around the core's scanner and features (``afford._core.scan``,
``afford._core.extract_features``): ``scan_files`` (scans read and written as PCD, PLY, NPY and
PNG), ``range_images`` (range images as pictures, the grids a behaviour's footprint sees) and
``feature_layout`` (where each of the 35,100 features lies, as JSON). Perceiving through a learned
model is ``afford.learning.perception``."""
