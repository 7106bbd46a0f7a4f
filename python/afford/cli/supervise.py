"""The ``afford`` command runs its work in a child process it supervises, so that Ctrl-C and
SIGTERM always end it.

A fit inside liblinear or libsvm holds the GIL for as long as it runs, and Python's signal handlers
wait for the GIL: a process that fits cannot answer an interrupt until the fit ends. The supervisor
is a process that only waits, so it always can: it passes the interrupt on to the child, and kills
the child (with everything it started) when it has not ended GRACE_S later. Linux only (the child
dies with the supervisor through PR_SET_PDEATHSIG); elsewhere the command runs in its own process.
"""

from __future__ import annotations

import atexit
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable
from types import FrameType
from typing import NoReturn

#: Seconds the child has to end by itself after an interrupt was passed on (it says what it kept);
#: a child still running then is in native code that does not return soon, and is killed.
GRACE_S = 3.0


def can_supervise() -> bool:
    """Whether this process can supervise a child: on Linux, from the main thread (which alone
    receives signals)."""
    return sys.platform.startswith("linux") and threading.current_thread() is threading.main_thread()


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def _signal(pid: int, signum: int, group: bool = True) -> None:
    """Sends ``signum`` to the child's process group (or the child alone), if it is still there."""
    try:
        if group:
            os.killpg(pid, signum)
        else:
            os.kill(pid, signum)
    except (ProcessLookupError, PermissionError):  # it has ended
        pass


def exit_child(work: Callable[[], object], odd_exit: int = 1) -> NoReturn:
    """Runs ``work()`` in a forked child and ends the child with its exit code, never returning:
    its int, a SystemExit's code, or ``odd_exit`` for anything else. An exception other than
    SystemExit is printed whole: the commands answer every error in one line themselves, so it is
    a defect. The child ends as a process of its own would: its worker pools ended, the exit
    handlers it registered itself run (not the parent's, which stay the parent's), its streams
    flushed, then ``os._exit`` (no buffer of the parent's written twice)."""
    code = odd_exit
    atexit._clear()  # the parent's exit handlers are the parent's: the child runs only its own
    try:
        result = work()
        code = result if isinstance(result, int) else odd_exit
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else odd_exit)
    except BaseException:
        traceback.print_exc()
    finally:
        try:
            _end_worker_pools()
            atexit._run_exitfuncs()  # e.g. joblib's removal of its shared-memory folders
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def _end_worker_pools() -> None:
    """Ends joblib's reusable worker processes (the SVM fits' loky pool). Left alone, they idle on
    for joblib's 300 s after their last task, holding the command's output open (a pipe it feeds
    stays open that long), and then its resource tracker warns of leaked semaphores and folders:
    ``os._exit`` skips the interpreter's shutdown that would end them."""
    reusable = sys.modules.get("joblib.externals.loky.reusable_executor")
    executor = getattr(reusable, "_executor", None)
    if executor is not None:
        end = getattr(executor, "terminate", None) or executor.shutdown  # terminate: joblib's, also its folders
        end()


def supervised(work: Callable[[], int], name: str, interrupted: Callable[[], None]) -> int:
    """``work()`` run in a forked child in a process group of its own; returns its exit code.

    An interrupt of this process (SIGINT or SIGTERM) reaches the child as SIGINT, once, and the
    child ends what it started itself; if the child has not ended GRACE_S later, its group is
    killed and ``interrupted()`` says so in the child's stead: 130. Ctrl-Z stops the child
    with this process, and ``fg`` continues both. A child that died of a signal is named in one
    line (``name``: error: ...) and the exit code is the shell's 128 + the signal's number."""
    sys.stdout.flush()
    sys.stderr.flush()
    # A background job of a non-interactive shell starts with SIGINT ignored: so does its supervisor.
    ignores_int = signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: the command itself
        def child() -> object:
            os.setpgid(0, 0)
            # Only the supervisor sends it SIGINT (a terminal's reaches the supervisor's group alone).
            signal.signal(signal.SIGINT, signal.default_int_handler)
            from afford.resources import die_with_parent

            die_with_parent(parent)
            return work()

        exit_child(child)
    try:
        os.setpgid(pid, pid)  # the child does it too: whichever runs first
    except (PermissionError, ProcessLookupError):
        pass

    def stop(signum: int, frame: FrameType | None) -> None:  # Ctrl-Z: the child stops with us
        _signal(pid, signal.SIGSTOP)
        signal.signal(signal.SIGTSTP, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTSTP)

    def resume(signum: int, frame: FrameType | None) -> None:  # fg / bg
        signal.signal(signal.SIGTSTP, stop)
        _signal(pid, signal.SIGCONT)

    handlers = {signal.SIGTERM: _raise_interrupt, signal.SIGTSTP: stop, signal.SIGCONT: resume}
    if not ignores_int:
        handlers[signal.SIGINT] = _raise_interrupt
    previous = {s: signal.signal(s, h) for s, h in handlers.items()}
    try:
        status, killed = _wait(pid)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    if killed:
        interrupted()
        return 130
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        why = ("was killed (SIGKILL: kill -9, or the kernel's out-of-memory killer)" if sig == signal.SIGKILL else
               f"died of {signal.Signals(sig).name} (signal {sig}): a defect of afford or of a library it calls; "
               "please report it with the command")
        print(f"{name}: error: the run {why}", file=sys.stderr)
        return 128 + sig
    return os.waitstatus_to_exitcode(status)


def _wait(pid: int) -> tuple[int, bool]:
    """The child's wait status, and whether it had to be killed after an interrupt."""
    deadline = None
    while True:
        try:
            if deadline is None:
                return os.waitpid(pid, 0)[1], False
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                return status, False
            if time.monotonic() >= deadline:
                _signal(pid, signal.SIGKILL)
                return os.waitpid(pid, 0)[1], True
            time.sleep(0.02)
        except KeyboardInterrupt:
            if deadline is None:  # the first interrupt is passed on; the grace period runs from it
                # To the child alone: it ends what it started (its workers) itself, in order.
                _signal(pid, signal.SIGINT, group=False)
                deadline = time.monotonic() + GRACE_S
