"""The expected-progress rule perceiving through grid networks (afford.learning.network).

:class:`NetworkPolicy` asks an ensemble of networks every behaviour's chance of success from one
scan of the networks' band (grid rows BAND, all their grids), and the chance of touching nothing
that stays put from the same scan: from an ensemble of networks of the clean outcome when it has
them (a networks folder's ``clean/``), else from the model's clean SVMs (whose relevant grids are
scanned too where they lie outside the band). One scan answers every behaviour the rule asks about
in a step, so a step's perception is one scan of the band, however many behaviours it weighs.

Online, a behaviour that touched something that stayed put corrects its clean SVM as
AffordancePolicy does; the networks themselves do not learn online (a failure is recorded, not
learned: ``learn`` returns False for it).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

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
    path = _networks_folder(folder)
    files = sorted(path.glob("network-*.npz"))
    if not files:
        raise ValueError(f"{folder}: no network-*.npz (afford bench network --out saves them)")
    return _of_outcome(files, "success")


def load_clean_networks(folder: str | Path) -> list[GridNetwork]:
    """The networks of the clean outcome beside a folder's networks of success (load_networks):
    every ``clean/network-*.npz`` (afford bench network --outcome clean --out FOLDER/clean); none
    when it has no ``clean/``.

    Raises
    ------
    ValueError
        When one is not a grid network of the clean outcome (naming the file).
    """
    return _of_outcome(sorted((_networks_folder(folder) / "clean").glob("network-*.npz")), "clean")


def _networks_folder(folder: str | Path) -> Path:
    """The folder of networks a name means: itself when it holds network-*.npz, else a model
    folder's or a shipped model's networks/ (model_networks), else itself (to be named as empty)."""
    path = Path(folder)
    if not path.is_dir() or not any(path.glob("network-*.npz")):
        path = model_networks(folder) or path
    return path


def _of_outcome(files: Sequence[Path], outcome: str) -> list[GridNetwork]:
    """The networks of these files, each checked to learn ``outcome``."""
    networks = [GridNetwork.load(f) for f in files]
    for f, net in zip(files, networks, strict=True):
        if net.outcome != outcome:
            where = "in a folder's clean/" if net.outcome == "clean" else "beside clean/, not in it"
            raise ValueError(f"{f}: a network of the {net.outcome} outcome where those of {outcome} are read "
                             f"(networks of the clean outcome go {where})")
    return networks


class NetworkPolicy(ExpectedProgress):
    """Chooses by expected progress with P(success) from ``networks`` (their mean) and P(clean) from
    ``clean_networks`` (their mean) when there are some, else from ``model``'s clean models (a
    behaviour without one counts as clean).

    Raises
    ------
    ValueError
        When the networks answer for other behaviours than one another, or the model has a clean
        model of a behaviour the networks do not answer for.
    """

    name = "networks"

    def __init__(self, networks: Sequence[GridNetwork], model: AffordanceModel, scanner: ScannerConfig | None = None,
                 online: bool = True, preferences: Preferences | None = None,
                 clean_networks: Sequence[GridNetwork] = ()) -> None:
        if not networks:
            raise ValueError("a network policy needs at least one network")
        names = networks[0].behaviours
        if any(n.behaviours != names or n.band != networks[0].band for n in [*networks, *clean_networks]):
            raise ValueError("the networks must answer for the same behaviours, in the same order, from one band")
        if any(n.outcome != "success" for n in networks) or any(n.outcome != "clean" for n in clean_networks):
            raise ValueError("a network policy's networks learn success, and its clean networks the clean outcome")
        unknown = sorted(set(model.clean) - set(names))
        if unknown and not clean_networks:
            raise ValueError(f"the model's clean models of {', '.join(unknown)} have no network answer")
        self.networks = list(networks)
        self.clean_networks = list(clean_networks)
        self.behaviours = list(names)
        # P(clean) from the clean networks when given (the model's clean SVMs are then not asked).
        clean_svms = {} if clean_networks else model.clean
        self.clean = {n: copy.copy(m) for n, m in clean_svms.items()} if online else dict(clean_svms)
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
        # The step's answers: P(success) and P(clean) of every behaviour (None: from the SVMs), the scan.
        self._answers: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None,
                             npt.NDArray[np.float32]] | None = None
        self._pending = (0, 0, 0)
        self._last: tuple[str, npt.NDArray[np.float32]] | None = None

    def probe(self, robot: Robot, behaviour: Behaviour, seed: int) -> tuple[float, float]:
        """P(success) and P(clean) of the behaviour: the step's first question scans the band and
        asks the networks about every behaviour at once; the others read those answers."""
        if self._answers is None:
            seen = scan_grids(robot, self.grids, self.layout, _scanner(self.scanner, seed))
            cleans = ensemble_proba(self.clean_networks, seen[None])[0] if self.clean_networks else None
            self._answers = (ensemble_proba(self.networks, seen[None])[0], cleans, seen)
            self._pending = self._perceived
        else:
            self._pending = (0, 0, 0)
        p, cleans, seen = self._answers
        k = self.behaviours.index(behaviour.name)
        clean = self.clean.get(behaviour.name)
        p_clean = (float(cleans[k]) if cleans is not None else 1.0 if clean is None
                   else float(clean.predict_proba(seen[None])[0, 1]))
        return float(p[k]), p_clean

    def cost(self, behaviour: str) -> tuple[int, int, int]:
        """What the last probe perceived: the band's scan for a step's first question, nothing after."""
        return self._pending

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        ranked = [b for b in ranked if b.name in self.behaviours]
        layout = self.layout
        self._answers = None
        full = (layout.beam_rows, layout.grid_rows * layout.grid_cols, layout.size)
        d = self.choose_by_value(robot, ranked, seed, heading, Decision(None), full)
        self._last = (d.behaviour, self._answers[2]) if d.behaviour is not None and self._answers else None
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


def network_policy(folder: str | Path, model: AffordanceModel, **options: Any) -> NetworkPolicy:
    """The NetworkPolicy of a networks folder (load_networks) and its clean networks
    (load_clean_networks; none: the model's clean SVMs), with NetworkPolicy's ``options``."""
    return NetworkPolicy(load_networks(folder), model, clean_networks=load_clean_networks(folder), **options)


def _grids_of(layout: FeatureLayout, models: Iterable[AffordanceClassifier]) -> set[int]:
    """The grids holding a relevant feature of any of the models."""
    return {loc.grid_row * layout.grid_cols + loc.grid_col for m in models
            for loc in (layout.locate(int(i)) for i in m.relevant_)}
