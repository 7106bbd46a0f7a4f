"""A property-based fuzzer of the ``afford`` command line (hypothesis).

It draws argument vectors for every sub-command from the parser itself: valid, boundary, empty,
negative, huge and non-UTF-8 values, and paths to missing, read-only, FIFO, device and folder
files beside real stores, models, worlds and scans. Each vector runs in a forked child (so the
package is imported once) in a fresh folder of fixtures, in its own process group, with a time
limit (SIGALRM) and an address-space limit (RLIMIT_AS), and must end as the CLI promises:

* exit 0, 1, 2 or 130, never a signal;
* no traceback; when it fails, one line on stderr (progress bars aside);
* within the time and memory limits, leaving no process of its group running.

Valid values of the options that size a run (trials, steps, rooms, sizes) are drawn small, so a
valid vector stays cheap; their invalid values are drawn huge. The commands whose every valid run
is long (demo's reproduction, reproduce, bench, experiment) are always given one invalid value:
they must refuse it before any work starts.

    python tests/fuzz/cli_fuzz.py --seconds 60     # ./setup.sh test runs this

replays the committed corpus (tests/fuzz/cli_corpus.json) first, then fuzzes for the given time.
A failing vector is written to build/fuzz/cli_findings/ with what it broke; once fixed, it joins
the corpus (``--add`` appends it).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from afford.cli.supervise import exit_child

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CORPUS = HERE / "cli_corpus.json"
FINDINGS = ROOT / "build" / "fuzz" / "cli_findings"

TIME_LIMIT_S = 45  # per vector: a refusal takes well under a second, a cheap valid run a few
MEMORY_LIMIT = 6 << 30  # bytes of address space per vector (the package and its threads need ~2 GB)
EXIT_CODES = (0, 1, 2, 130)
NON_UTF8 = os.fsdecode(b"scan-\xff\xfe.npy")  # a file name of other bytes, as Python carries it

# --- the fixtures every vector's folder holds (names relative to it)
STORE, MODEL, RUN, WORLD, SCAN = "store.zarr", "model", "run", "world.xml", "scan.npy"
PATHS = [STORE, MODEL, RUN, WORLD, SCAN, NON_UTF8, "missing.zarr", "missing/deeper/x.json", "text.txt", "folder",
         "fifo", "/dev/zero", "/dev/null", "readonly/out", "text.txt/below", "bad.npy", "bad.xml", "x" * 5000,
         "complex", "cluttered_room", "complex_arena", "-", "."]


@dataclass
class Outcome:
    argv: list[str]
    code: int | None  # exit status, or None when a signal ended it
    signal: int | None
    stderr: str
    seconds: float
    leftovers: int = 0  # processes of its group still running after it ended
    problems: list[str] = field(default_factory=list)


def _progress_line(line: str) -> bool:
    """A tqdm bar's line (its carriage returns or its 'NN%|' gauge), not a message."""
    return "\r" in line or re.search(r"\d+%\|", line) is not None or re.search(r"\d+it \[", line) is not None


def judge(o: Outcome, seconds: float = TIME_LIMIT_S) -> list[str]:
    """What the outcome broke of the CLI's promises (none: it kept them)."""
    problems = []
    if o.signal == signal.SIGALRM:
        problems.append(f"ran over the {seconds} s limit")
    elif o.signal is not None:
        problems.append(f"died of signal {signal.Signals(o.signal).name}")
    elif o.code not in EXIT_CODES:
        problems.append(f"exit status {o.code}, expected one of {EXIT_CODES}")
    if "Traceback (most recent call last)" in o.stderr:
        problems.append("printed a traceback")
    if o.code not in (None, 0):
        lines = [ln for ln in o.stderr.splitlines() if ln.strip() and not _progress_line(ln)]
        if len(lines) != 1:
            problems.append(f"failed with {len(lines)} lines on stderr, expected one")
        elif not lines[0].startswith("afford"):
            problems.append(f"its error line does not name the command: {lines[0][:120]!r}")
    if o.leftovers:
        problems.append(f"left {o.leftovers} processes of its group running")
    return problems


def _session_alive(sid: int) -> list[int]:
    """Processes of the session that are not zombies (the command's supervisor, the command it
    runs in a group of its own, and whatever those started)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":
            alive.append(int(entry.name))
    return alive


def run_case(argv: Sequence[str], folder: Path, seconds: int = TIME_LIMIT_S, memory: int = MEMORY_LIMIT,
             target: Any = None) -> Outcome:
    """``afford argv`` (or ``target(argv)``) in a forked child in ``folder``, judged."""
    argv = list(argv)
    r, w = os.pipe()
    t = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child: its own session, its limits, stderr into the pipe
        def child() -> object:
            os.setsid()
            import faulthandler

            faulthandler.disable()  # a runner's fault handler writes elsewhere; a signal is what is judged
            os.close(r)
            os.chdir(folder)
            null = os.open(os.devnull, os.O_RDWR)
            os.dup2(null, 0)
            os.dup2(null, 1)
            os.dup2(w, 2)
            # Python's own streams on those descriptors (a test runner may have replaced them)
            sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
            sys.stderr = open(2, "w", closefd=False, errors="backslashreplace")  # noqa: SIM115
            os.environ["BROWSER"] = "true"  # afford view opens its page with a command that does nothing
            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
            signal.signal(signal.SIGALRM, signal.SIG_DFL)
            signal.alarm(seconds)
            if target is None:  # the afford command itself: supervised (afford.cli.supervise)
                from afford.cli import main

                return main(argv, supervise=True)
            return target(argv)

        exit_child(child, odd_exit=97)
    os.close(w)
    # Read stderr until the child ends (a worker it left behind may hold the pipe open for ever).
    import select

    os.set_blocking(r, False)
    chunks: list[bytes] = []
    status = None
    while True:
        ready, _, _ = select.select([r], [], [], 0.05)
        while ready:
            try:
                chunk = os.read(r, 1 << 16)
            except BlockingIOError:
                break
            if not chunk:
                break
            chunks.append(chunk)
        if status is not None:
            break
        done, st = os.waitpid(pid, os.WNOHANG)
        if done:
            status = st  # one more pass drains what it wrote last
    os.close(r)
    elapsed = time.perf_counter() - t
    leftovers: list[int] = []
    for _ in range(20):  # a worker may take a moment to see its parent gone
        leftovers = _session_alive(pid)
        if not leftovers:
            break
        time.sleep(0.1)
    for left in leftovers:
        try:
            os.kill(left, signal.SIGKILL)
        except ProcessLookupError:
            pass
    o = Outcome(argv, os.waitstatus_to_exitcode(status) if os.WIFEXITED(status) else None,
                os.WTERMSIG(status) if os.WIFSIGNALED(status) else None,
                b"".join(chunks).decode("utf-8", "backslashreplace"), elapsed, len(leftovers))
    o.problems = judge(o, seconds)
    return o


# --- fixtures

def make_fixtures(root: Path) -> Path:
    """The fixtures' pristine copy under ``root`` (built once per fuzzing run): a 4-trial store, the
    shipped model, a 2-step navigation run, a world, a scan, and files of the wrong kind."""
    import numpy as np

    pristine = root / "pristine"
    pristine.mkdir(parents=True)
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    afford = [sys.executable, "-m", "afford.cli"]
    subprocess.run([*afford, "explore", "--trials", "4", "--out", str(pristine / STORE), "--workers", "1",
                    "--chunk", "2", "--quiet"], check=True, env=env, stdout=subprocess.DEVNULL)
    subprocess.run([*afford, "navigate", "complex", "--steps", "2", "--out", str(pristine / RUN), "--no-video",
                    "--quiet"], check=True, env=env, stdout=subprocess.DEVNULL)
    from afford.learning import AffordanceModel

    AffordanceModel.load("complex").save(pristine / MODEL)
    shutil.copyfile(ROOT / "worlds" / "complex_arena.xml", pristine / WORLD)
    np.save(pristine / SCAN, np.full((720, 720), 3.0, dtype=np.float32))
    np.save(pristine / NON_UTF8, np.full((720, 720), 3.0, dtype=np.float32))
    (pristine / "text.txt").write_text("not what any command reads\n")
    (pristine / "bad.npy").write_bytes(b"\x93NUMPY\x01\x00garbage")
    (pristine / "bad.xml").write_text("<world><box size='1 1'/>")
    (pristine / "folder").mkdir()
    return pristine


def case_folder(pristine: Path, root: Path) -> Path:
    """A fresh folder of the fixtures for one vector (it may write, repair or delete in it)."""
    folder = Path(tempfile.mkdtemp(dir=root, prefix="case-"))
    for item in pristine.iterdir():
        (shutil.copytree if item.is_dir() else shutil.copyfile)(item, folder / item.name)
    os.mkfifo(folder / "fifo")
    (folder / "readonly").mkdir()
    os.chmod(folder / "readonly", 0o555)
    return folder


# --- what to draw, from the parser

#: Small valid values of the options that size a run, and what the fuzzer adds to keep a valid
#: vector cheap (an option the vector draws itself replaces it).
SMALL = {"--trials": ["1", "2", "3"], "--steps": ["1", "2"], "--rooms": ["1"], "--size": ["2"], "--frames": ["2"],
         "--noise-trials": ["0", "1"], "--train": ["2", "3"], "--test": ["1"], "--samples": ["2"],
         "--repeats": ["1"], "--chunk": ["1", "2", "16"], "--trial": ["0", "3"], "--workers": ["1", "2"],
         "--jobs": ["1", "-1"], "--random": ["1"]}
CHEAP = {"learn": ["--noise-trials", "0", "--curve", "none", "--no-compare", "--behaviours", "move-forward",
                   "--quiet"],
         "navigate": ["--steps", "2", "--no-video", "--quiet"], "evaluate": ["--rooms", "1", "--steps", "2",
                                                                            "--policies", "baseline", "--no-pictures",
                                                                            "--quiet"],
         "explore": ["--quiet"], "demo": ["--only-behaviours"], "view": ["--frames", "2"]}
#: Commands whose valid runs all take minutes: every vector for them ends with a value afford (not
#: argparse) must refuse, before any work starts.
HEAVY = ("demo", "reproduce", "bench", "experiment")
REFUSED = {"--workers": "0", "--jobs": "0", "--seed": "-1", "--repeats": "0", "--size": "100000000", "--trials": "0",
           "--scales": "1e9", "--sizes": "-1", "--agreement": "-1", "--world": "missing.xml", "--readme": "missing.md"}
LISTS = {"--behaviours": ["move-forward", "turn-left", "move-forward,turn-right", "fly", "move-forward,move-forward"],
         "--categories": ["box", "sphere,cylinder", "dragon"], "--penalties": ["l2", "l1,l2", "l3"],
         "--C": ["1", "0.5,2", "1e308", "0", "-1", "nan", "1,,2"], "--kernel-C": ["2", "1e5", "nan"],
         "--gammas": ["1", "0", "1e7", "inf"], "--curve": ["none", "0.5", "1.5", "0", "nan"],
         "--seeds": ["1", "1,2", "3-1", "0-100000000", "-5"], "--scales": ["1", "0.7,1", "1e9", "0", "nan"],
         "--sizes": ["8", "-1", "1e9"], "--policies": ["baseline", "learned,oracle", "oracle,fly"],
         "--heading-deg": ["0", "90", "none", "nan", "1e308"], "--min-probability": ["0.9", "none", "1", "nan"],
         "--compare": ["none", "all", "move-forward", "fly"], "--kernel": ["linear", "rbf", "poly"],
         "--scheduler": ["tcp://127.0.0.1:9", "nonsense"], "--footprint": ["move-forward", "fly"],
         "--behaviour": ["move-forward", "fly"], "--rule": ["expected", "gate"], "--env": ["simple", "complex"]}
INTS = ["0", "-1", "1", "2", "-9223372036854775809", "9223372036854775808", "100000000", "10" * 15, "1e23", "nan",
        "", " ", "abc", "\u0661", os.fsdecode(b"\xff")]
FLOATS = ["0", "-1", "0.1", "1", "nan", "inf", "-inf", "1e308", "1e-320", "", "x", os.fsdecode(b"\xff")]
JUNK = ["", " ", "--", "-1", "\x00", os.fsdecode(b"\xc3\x28"), "a" * 10000, "\u202e", "${HOME}", "*"]


@dataclass(frozen=True)
class Option:
    flags: tuple[str, ...]
    kind: str  # "flag", "int", "float", "text", "choice", "positional"
    choices: tuple[str, ...] = ()
    required: bool = False


def commands() -> dict[str, list[Option]]:
    """Every sub-command's arguments, read off afford's own parser."""
    from afford.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out: dict[str, list[Option]] = {}
    for name, p in sub.choices.items():
        options = []
        for a in p._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            if not a.option_strings:
                options.append(Option((a.dest,), "positional", tuple(map(str, a.choices or ())), a.nargs != "?"))
            elif a.nargs == 0:
                options.append(Option(tuple(a.option_strings), "flag"))
            elif a.choices:
                options.append(Option(tuple(a.option_strings), "choice", tuple(map(str, a.choices)), a.required))
            else:
                kind = "int" if a.type is int else "float" if a.type is float else "text"
                options.append(Option(tuple(a.option_strings), kind, (), a.required))
        out[name] = options
    return out


def argv_strategy(spec: dict[str, list[Option]]) -> Any:
    """Hypothesis's strategy of argument vectors (without the program's name)."""
    from hypothesis import strategies as st

    def value(option: Option, draw: Any) -> str:
        """A value for the option: valid, boundary or hostile."""
        flag = option.flags[0]
        if option.kind == "choice" or (option.kind == "positional" and option.choices):
            if draw(st.booleans()):
                return str(draw(st.sampled_from(option.choices)))
            return str(draw(st.sampled_from(["", "fly", option.choices[0].upper()])))
        if flag in SMALL and draw(st.integers(0, 2)):
            return str(draw(st.sampled_from(SMALL[flag])))
        if option.kind == "int":
            return str(draw(st.sampled_from(INTS)))
        if option.kind == "float":
            return str(draw(st.sampled_from(FLOATS)))
        if flag in LISTS and draw(st.integers(0, 3)):
            return str(draw(st.sampled_from(LISTS[flag])))
        if draw(st.integers(0, 4)):
            return str(draw(st.sampled_from(PATHS)))
        return str(draw(st.sampled_from(JUNK)))

    @st.composite
    def vectors(draw: Any) -> list[str]:
        name = draw(st.sampled_from(sorted(spec)))
        options = spec[name]
        argv = [name]
        chosen = [o for o in options if o.required or draw(st.integers(0, 3)) == 0]
        for o in chosen:
            if o.kind == "positional":
                argv.append(value(o, draw))
                continue
            if o.kind == "flag":
                argv.append(o.flags[0])
                continue
            if o.required and draw(st.integers(0, 9)) == 0:
                continue  # a required option left out
            argv += [o.flags[0], value(o, draw)]
        if draw(st.integers(0, 9)) == 0:
            argv.append(draw(st.sampled_from(["--bogus", "-x", "extra", "--steps=", "--seed=-1"])))
        cheap = CHEAP.get(name, [])
        i = 0
        while i < len(cheap):
            flag = cheap[i]
            takes = i + 1 < len(cheap) and not cheap[i + 1].startswith("--")
            if flag not in argv:  # a flag the vector drew keeps its drawn value
                argv += cheap[i:i + 2] if takes else [flag]
            i += 2 if takes else 1
        if name in HEAVY:  # the last value of an option wins: this one must be refused before any work
            flags = sorted(f for o in options for f in o.flags if f in REFUSED)
            flag = draw(st.sampled_from(flags))
            argv += [flag, REFUSED[flag]]
        return argv

    return vectors()


# --- the run

def load_corpus() -> list[list[str]]:
    return [list(map(str, c)) for c in json.loads(CORPUS.read_text(encoding="utf-8"))["cases"]]


def report(o: Outcome) -> str:
    shown = " ".join(a if len(a) < 80 else a[:40] + f"...({len(a)} chars)" for a in o.argv)
    tail = o.stderr.strip().splitlines()[-3:]
    return f"afford {shown}\n  -> {'; '.join(o.problems)} ({o.seconds:.1f} s)\n  stderr: " + "\n          ".join(tail)


def fuzz(seconds: float, root: Path, log: Any = sys.stdout) -> list[Outcome]:
    """Replays the corpus, then fuzzes until ``seconds`` have passed; returns the failures."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    import afford._core  # noqa: F401  (imported once, before the forks)
    import afford.cli  # noqa: F401

    pristine = make_fixtures(root)
    failures: list[Outcome] = []
    ran = 0

    def one(argv: list[str]) -> None:
        nonlocal ran
        folder = case_folder(pristine, root)
        try:
            o = run_case(argv, folder)
        finally:
            os.chmod(folder / "readonly", 0o755)
            shutil.rmtree(folder, ignore_errors=True)
        ran += 1
        if o.problems:
            failures.append(o)
            print(report(o), file=log, flush=True)

    corpus = load_corpus()
    for argv in corpus:
        one(argv)
    print(f"cli fuzz: corpus of {len(corpus)} vectors replayed, {len(failures)} failing", file=log, flush=True)
    spec = commands()
    start = time.monotonic()
    rounds = 0
    while time.monotonic() - start < seconds:
        rounds += 1

        @hseed(rounds)
        @settings(max_examples=5, deadline=None, database=None, phases=[Phase.generate],
                  suppress_health_check=list(HealthCheck))
        @given(argv_strategy(spec))
        def round_(argv: list[str]) -> None:
            if time.monotonic() - start < seconds:
                one(argv)

        round_()
    print(f"cli fuzz: {ran - len(corpus)} drawn vectors in {time.monotonic() - start:.0f} s, "
          f"{len(failures)} failing in all", file=log, flush=True)
    return failures


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=60.0, help="how long to draw vectors after the corpus")
    parser.add_argument("--add", metavar="FINDING", help="append a finding's vector (a JSON file) to the corpus")
    args = parser.parse_args(argv)
    if args.add:
        case = json.loads(Path(args.add).read_text(encoding="utf-8"))["argv"]
        data = json.loads(CORPUS.read_text(encoding="utf-8"))
        data["cases"].append(case)
        CORPUS.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
        print(f"added to {CORPUS}: afford {' '.join(case)}")
        return 0
    with tempfile.TemporaryDirectory(prefix="afford-cli-fuzz-") as tmp:
        failures = fuzz(args.seconds, Path(tmp))
    if failures:
        FINDINGS.mkdir(parents=True, exist_ok=True)
        for i, o in enumerate(failures):
            (FINDINGS / f"finding-{i}.json").write_text(json.dumps(
                {"argv": o.argv, "problems": o.problems, "stderr": o.stderr[-4000:]}, indent=1) + "\n",
                encoding="utf-8")
        print(f"the CLI fuzzer found {len(failures)} failing vectors (in {FINDINGS}): fix each, then add it to the "
              f"corpus with python {Path(__file__).relative_to(ROOT)} --add FILE", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
