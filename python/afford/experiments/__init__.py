"""The thesis's experiments beyond training (chapter 6): systematic sweeps of single objects (6.4),
apertures (6.6), generalisation over object categories (6.3) and body scaling."""

from afford.experiments.sweeps import Sweep, SweepResult, aperture_sweep, critical_width, run_sweep, systematic_sweeps

__all__ = ["Sweep", "SweepResult", "aperture_sweep", "critical_width", "run_sweep", "systematic_sweeps"]
