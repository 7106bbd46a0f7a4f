"""The CLI fuzzer's judge (tests/fuzz/cli_fuzz.py) must see each way a command can break its
promises, or the fuzzer's clean runs mean nothing: a traceback, a signal, a run over time, memory
run out, a worker left running, an error of several lines. Each is staged by a fake command in the
fuzzer's own forked runner; then the real parser's refusals are checked to be one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fuzz"))
import cli_fuzz  # noqa: E402


def _raises(argv: list[str]) -> int:
    raise AttributeError("'NoneType' object has no attribute 'robot'")


def _segfaults(argv: list[str]) -> int:
    os.kill(os.getpid(), signal.SIGSEGV)
    return 0


def _sleeps(argv: list[str]) -> int:
    time.sleep(30)
    return 0


def _leaves_a_worker(argv: list[str]) -> int:
    subprocess.Popen(["sleep", "30"])
    return 0


def _supervised(work: object) -> object:
    """The fake command as the afford command runs it: in a child of the supervisor
    (afford.cli.supervise), in a process group of its own."""
    from afford.cli.supervise import supervised

    return lambda argv: supervised(lambda: work(argv), "afford learn", lambda: None)  # type: ignore[operator]


def _two_lines(argv: list[str]) -> int:
    print("afford learn: error: one\nand another", file=sys.stderr)
    return 2


def _one_line(argv: list[str]) -> int:
    print("\r 40%|####      | 4/10 [00:01<00:01]", file=sys.stderr)  # a progress bar is not a message
    print("afford learn: error: --C must be a number in [1e-06, 10000], got 1e308", file=sys.stderr)
    return 2


def _allocates(argv: list[str]) -> int:
    blocks = [bytearray(1 << 28) for _ in range(64)]  # 16 GiB
    return len(blocks)


@pytest.mark.parametrize(("target", "seconds", "problem"), [
    (_raises, 10, "printed a traceback"),
    (_segfaults, 10, "died of signal SIGSEGV"),
    (_sleeps, 1, "ran over the 1 s limit"),
    (_leaves_a_worker, 10, "left 1 processes of its group running"),
    # The supervisor names the signal, in one line, and exits 128 + its number.
    (_supervised(_segfaults), 10, "exit status 139, expected one of (0, 1, 2, 130)"),
    (_supervised(_leaves_a_worker), 10, "left 1 processes of its group running"),
    (_two_lines, 10, "failed with 2 lines on stderr, expected one"),
    (_allocates, 10, "printed a traceback"),
])
def test_the_judge_names_each_broken_promise(tmp_path: Path, target, seconds: int, problem: str) -> None:
    o = cli_fuzz.run_case(["x"], tmp_path, seconds=seconds, memory=1 << 30, target=target)
    assert problem in o.problems, o


def test_a_one_line_refusal_beside_a_progress_bar_keeps_the_promises(tmp_path: Path) -> None:
    o = cli_fuzz.run_case(["x"], tmp_path, target=_one_line)
    assert o.code == 2 and o.problems == []


def test_the_parsers_refusals_are_one_line(tmp_path: Path) -> None:
    """argparse printed its usage before the error (four to six lines); afford's parser says the
    error alone, pointing at --help."""
    for argv, said in ([[], "the following arguments are required: command"],
                       [["explore"], "the following arguments are required: --trials, --out"],
                       [["scan", "--seed", "1e23", "--png", "a.png"], "invalid int value: '1e23'"]):
        o = cli_fuzz.run_case(argv, tmp_path)
        assert o.code == 2 and o.problems == [], o
        assert said in o.stderr and "--help" in o.stderr


def test_the_strategy_reaches_every_command_and_its_options() -> None:
    """Vectors drawn from the parser: every sub-command appears, and the heavy ones never come
    without a value they must refuse."""
    from hypothesis import HealthCheck, given, settings

    spec = cli_fuzz.commands()
    assert {"explore", "learn", "navigate", "evaluate", "view", "perceive", "verify"} <= set(spec)
    seen: set[str] = set()

    @settings(max_examples=400, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(cli_fuzz.argv_strategy(spec))
    def draw(argv: list[str]) -> None:
        seen.add(argv[0])
        if argv[0] in cli_fuzz.HEAVY:
            assert argv[-2] in cli_fuzz.REFUSED and argv[-1] == cli_fuzz.REFUSED[argv[-2]], argv

    draw()
    assert seen == set(spec)


def test_every_heavy_command_refuses_its_last_value_before_any_work(tmp_path: Path) -> None:
    """What the fuzzer relies on to keep the heavy commands cheap: each REFUSED value is refused
    by afford itself, in one line, at once."""
    spec = cli_fuzz.commands()
    for name in cli_fuzz.HEAVY:
        flags = sorted(f for o in spec[name] for f in o.flags if f in cli_fuzz.REFUSED)
        assert flags, name
        for flag in flags:
            argv = [name, *(["all"] if name == "bench" else ["systematic", "complex"] if name == "experiment" else []),
                    *(["--out", "o"] if name == "experiment" else []), flag, cli_fuzz.REFUSED[flag]]
            o = cli_fuzz.run_case(argv, tmp_path, seconds=20)
            assert o.code == 2 and o.problems == [] and o.seconds < 10, o
