"""Shared fixtures; `report` lines are printed in pytest's terminal summary, so figures that a test
checks (success rates, displacements) are visible in every run, CI's included."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

_REPORT: list[str] = []


@pytest.fixture
def report() -> Iterator[list[str]]:
    lines: list[str] = []
    yield lines
    _REPORT.extend(lines)


@pytest.fixture(scope="session")
def complex_store(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str, int, int], Path]:
    """Makes a small complex-environment store on demand: complex_store(folder name, trials, run
    seed) explores it (2 workers, chunks of 20 trials) into a fresh folder and gives its path. The
    same three arguments give the same store, explored once a session: a test reads it, never
    changes it."""
    from afford.exploration import EnvironmentConfig, TrialConfig, run_trials

    made: dict[tuple[str, int, int], Path] = {}

    def make(name: str, trials: int, seed: int) -> Path:
        if (name, trials, seed) not in made:
            out = tmp_path_factory.mktemp(name) / "complex.zarr"
            run_trials(TrialConfig(EnvironmentConfig.complex()), trials, seed=seed, out=out, workers=2, chunk=20,
                       progress=False)
            made[name, trials, seed] = out
        return made[name, trials, seed]

    return make


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if _REPORT:
        terminalreporter.section("afford figures")
        for line in _REPORT:
            terminalreporter.write_line(line)
