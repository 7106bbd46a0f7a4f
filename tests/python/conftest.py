"""Shared fixtures; `report` lines are printed in pytest's terminal summary, so figures that a test
checks (success rates, displacements) are visible in every run, CI's included."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

_REPORT: list[str] = []


@pytest.fixture
def report() -> Iterator[list[str]]:
    lines: list[str] = []
    yield lines
    _REPORT.extend(lines)


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if _REPORT:
        terminalreporter.section("afford figures")
        for line in _REPORT:
            terminalreporter.write_line(line)
