"""The ``afford`` command line: the parser (``parser``), the checks every command's arguments pass
before any work (``checks``), the commands (``tools``, ``pipeline``, ``studies``) and the
supervisor that keeps them interruptible (``supervise``)."""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Sequence
from typing import Any

from afford.cli.checks import (
    BODY_SCALES,
    MAX_BODY_TRIALS,
    MAX_SEED,
    MAX_STEPS,
    MAX_SYSTEMATIC_SIZE,
    check_counts,
    check_inputs,
    check_outputs,
    check_text,
)
from afford.cli.parser import build_parser
from afford.cli.supervise import can_supervise, supervised

__all__ = ["BODY_SCALES", "MAX_BODY_TRIALS", "MAX_SEED", "MAX_STEPS", "MAX_SYSTEMATIC_SIZE", "build_parser", "main",
           "run"]


def main(argv: Sequence[str] | None = None, supervise: bool | None = None) -> int:
    """Entry point of the ``afford`` command: ``argv`` (default: the process's arguments) parsed and
    run. With ``supervise`` (default: when ``argv`` is None, i.e. as the ``afford`` command) the
    command runs in a child process that afford.cli.supervise keeps interruptible; a caller that
    passes ``argv`` runs it in its own process."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(argv) if argv is not None else sys.argv[1:]  # as typed: the models record it
    if getattr(args, "repeats", 1) is not None and getattr(args, "repeats", 1) < 1:
        parser.error("--repeats must be at least 1")
    if (argv is None if supervise is None else supervise) and can_supervise():
        return supervised(lambda: run(args), f"afford {args.command}", lambda: _interrupted(args.command))
    return run(args)


def _interrupted(command: str) -> None:
    # A run that writes a store resumes from its commits; the others start again.
    again = "rerun the same command to resume" if command == "explore" else "nothing was kept"
    print(f"afford {command}: interrupted; {again}", file=sys.stderr)


def run(args: Any) -> int:
    """One parsed command (build_parser's namespace, with ``argv``) run here, its arguments checked
    first. One line for the user, never a traceback: exit 2 for input afford or the file system
    refused (the message names the file or value), 1 for a simulation that failed, 130 for Ctrl-C
    or SIGTERM."""
    import signal

    from afford._core import SimulationError

    def terminated(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt  # SIGTERM (kill, a scheduler's stop) ends a command as Ctrl-C does

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, terminated)
    try:
        check_text(args)
        check_counts(args)
        check_outputs(args)
        check_inputs(args)
        code: int = args.func(args)
    except KeyboardInterrupt:
        _interrupted(args.command)
        return 130
    except BrokenPipeError:
        # The reader of stdout left (afford ... | head): what it read was whole lines; nothing to say.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (ValueError, KeyError, OSError) as exc:  # FileNotFoundError and PermissionError among them
        message = str(exc).strip("'\"") if isinstance(exc, KeyError) else str(exc)
        print(f"afford {args.command}: error: {message}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"afford {args.command}: error: the simulation failed: {exc}", file=sys.stderr)
        return 1
    return code
