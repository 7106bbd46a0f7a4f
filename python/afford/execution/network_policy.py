"""The expected-progress rule perceiving through grid networks (afford.learning.network).

:class:`NetworkPolicy` asks an ensemble of networks every behaviour's chance of success from one
scan of the networks' band (grid rows BAND, all their grids), and the model's clean SVMs the chance
of touching nothing that stays put, from the same scan (their relevant grids are scanned too where
they lie outside the band). One scan answers every behaviour the rule asks about in a step, so a
step's perception is one scan of the band, however many behaviours it weighs.

Online, a behaviour that touched something that stayed put corrects its clean model as
AffordancePolicy does; the networks themselves do not learn online (a failure is recorded, not
learned: ``learn`` returns False for it).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from afford._core import Behaviour, FeatureLayout, Robot, ScannerConfig
from afford.execution.policies import Decision, ExpectedProgress, Preferences, _scanner
from afford.learning import AffordanceModel
from afford.learning.classifier import AffordanceClassifier
from afford.learning.network import GridNetwork, band_columns, ensemble_proba
from afford.learning.perception import scan_grids


def model_networks(model: str | Path) -> Path | None:
    """The ``networks/`` folder of a model folder or a shipped model's name, when it holds grid
    networks (``network-*.npz``); None otherwise (the model perceives through its SVMs)."""
    try:
        folder = AffordanceModel.resolve(model) / "networks"
    except FileNotFoundError:
        return None
    return folder if any(folder.glob("network-*.npz")) else None


def load_networks(folder: str | Path) -> list[GridNetwork]:
    """Every ``network-*.npz`` of a folder (afford bench network --out), in the order of their names;
    a model folder or a shipped model's name (``complex``) gives the networks of its ``networks/``.

    Raises
    ------
    ValueError
        When the folder holds none, or one is not a grid network (naming the file).
    """
    path = Path(folder)
    if not path.is_dir() or not any(path.glob("network-*.npz")):
        path = model_networks(folder) or path
    files = sorted(path.glob("network-*.npz"))
    if not files:
        raise ValueError(f"{folder}: no network-*.npz (afford bench network --out saves them)")
    return [GridNetwork.load(f) for f in files]


class NetworkPolicy(ExpectedProgress):
    """Chooses by expected progress with P(success) from ``networks`` (their mean) and P(clean) from
    ``model``'s clean models (a behaviour without one counts as clean).

    Raises
    ------
    ValueError
        When the networks answer for other behaviours than one another, or the model has a clean
        model of a behaviour the networks do not answer for.
    """

    name = "networks"

    def __init__(self, networks: Sequence[GridNetwork], model: AffordanceModel, scanner: ScannerConfig | None = None,
                 online: bool = True, preferences: Preferences | None = None) -> None:
        if not networks:
            raise ValueError("a network policy needs at least one network")
        names = networks[0].behaviours
        if any(n.behaviours != names or n.band != networks[0].band for n in networks):
            raise ValueError("the networks must answer for the same behaviours, in the same order, from one band")
        unknown = sorted(set(model.clean) - set(names))
        if unknown:
            raise ValueError(f"the model's clean models of {', '.join(unknown)} have no network answer")
        self.networks = list(networks)
        self.behaviours = list(names)
        self.clean = {n: copy.copy(m) for n, m in model.clean.items()} if online else dict(model.clean)
        self.layout = model.layout
        self.preferences = preferences if preferences is not None else Preferences()
        self.scanner = scanner
        self.online = online
        self.updates = 0
        band = range(networks[0].band[0] * self.layout.grid_cols, networks[0].band[1] * self.layout.grid_cols)
        self.grids = sorted(set(band) | _grids_of(self.layout, self.clean.values()))
        read = band_columns(self.layout, networks[0].band)
        for m in self.clean.values():
            read = np.union1d(read, m.relevant_)
        rows = [g // self.layout.grid_cols for g in self.grids]
        self._perceived = ((max(rows) + 1 - min(rows)) * self.layout.beams_per_grid, len(self.grids), int(read.size))
        self._answers: tuple[npt.NDArray[np.float64], npt.NDArray[np.float32]] | None = None
        self._pending = (0, 0, 0)
        self._last: tuple[str, npt.NDArray[np.float32]] | None = None

    def probe(self, robot: Robot, behaviour: Behaviour, seed: int) -> tuple[float, float]:
        """P(success) and P(clean) of the behaviour: the step's first question scans the band and
        asks the networks about every behaviour at once; the others read those answers."""
        if self._answers is None:
            seen = scan_grids(robot, self.grids, self.layout, _scanner(self.scanner, seed))
            self._answers = (ensemble_proba(self.networks, seen[None])[0], seen)
            self._pending = self._perceived
        else:
            self._pending = (0, 0, 0)
        p, seen = self._answers
        clean = self.clean.get(behaviour.name)
        p_clean = 1.0 if clean is None else float(clean.predict_proba(seen[None])[0, 1])
        return float(p[self.behaviours.index(behaviour.name)]), p_clean

    def cost(self, behaviour: str) -> tuple[int, int, int]:
        """What the last probe perceived: the band's scan for a step's first question, nothing after."""
        return self._pending

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        ranked = [b for b in ranked if b.name in self.behaviours]
        layout = self.layout
        self._answers = None
        full = (layout.beam_rows, layout.grid_rows * layout.grid_cols, layout.size)
        d = self.choose_by_value(robot, ranked, seed, heading, Decision(None), full)
        self._last = (d.behaviour, self._answers[1]) if d.behaviour is not None and self._answers else None
        return d

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        """A contact with something that stayed put corrects the behaviour's clean model; a failure
        teaches the networks nothing (they do not learn online)."""
        if not self.online or self._last is None or self._last[0] != behaviour:
            return False
        if clean is False and behaviour in self.clean:
            self.clean[behaviour].update(self._last[1], afforded=False)
            self.updates += 1
            self._last = None
            return True
        return False


def _grids_of(layout: FeatureLayout, models: Iterable[AffordanceClassifier]) -> set[int]:
    """The grids holding a relevant feature of any of the models."""
    return {loc.grid_row * layout.grid_cols + loc.grid_col for m in models
            for loc in (layout.locate(int(i)) for i in m.relevant_)}
