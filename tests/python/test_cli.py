"""The command line: the demo's table, the behaviours table and the physics benchmark's JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import afford
from afford.cli import main


def test_demo_prints_the_seven_behaviours(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out_json = tmp_path / "demo.json"
    assert main(["demo", "--only-behaviours", "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    for b in afford.BEHAVIOURS:
        assert b.name in text
    rows = json.loads(out_json.read_text())["behaviours"]
    assert [r["behaviour"] for r in rows] == [b.name for b in afford.BEHAVIOURS]
    # The demo's outcomes are the core's: re-run one and compare.
    world = afford.load_world("complex_arena")
    fwd = world.robot.perform(afford.behaviour_named("move-forward"))
    row = rows[3]
    assert row["longitudinal"] == fwd.longitudinal and row["success"] == fwd.success
    assert f"{sum(r['success'] for r in rows)} of 7 behaviours afforded" in text


def test_demo_as_a_command() -> None:
    done = subprocess.run([sys.executable, "-m", "afford.cli", "demo", "--only-behaviours"], capture_output=True,
                          text=True, check=True)
    assert "turn-sharp-right" in done.stdout


def test_bad_world_is_a_clear_error(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.xml"
    bad.write_text('<world version="1"><object name="x"/></world>')
    assert main(["demo", "--only-behaviours", "--world", str(bad)]) == 2
    assert "bad.xml:1:" in capsys.readouterr().err
    # A world file that does not exist is an error, even where a shipped world has its name.
    for missing in ("nope/complex_arena.xml", "nope/complex_arena", "complex_arena.xml"):
        assert main(["demo", "--only-behaviours", "--world", str(tmp_path / missing)]) == 2
        assert f"no world file {tmp_path / missing}" in capsys.readouterr().err
    assert main(["scan", "--world", "nope/complex_arena.xml", "--png", str(tmp_path / "s.png")]) == 2
    assert "no world file nope/complex_arena.xml" in capsys.readouterr().err
    assert main(["demo", "--only-behaviours", "--world", "complex_arenaa"]) == 2
    assert "one of the shipped worlds: " in capsys.readouterr().err


def test_behaviours_json(tmp_path: Path) -> None:
    out = tmp_path / "b.json"
    assert main(["behaviours", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["behaviours"]
    fwd = next(r for r in rows if r["behaviour"] == "move-forward")
    assert abs(fwd["free_longitudinal"] - 0.8) < 0.03
    assert all(r["success"] for r in rows)  # the empty arena affords everything


def test_bench_physics_json(tmp_path: Path, report: list[str]) -> None:
    out = tmp_path / "physics.json"
    assert main(["bench", "physics", "--repeats", "1", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert set(r["ms_per_behaviour"]) == {"0", "10", "40"}
    # More objects never make a behaviour cheaper by more than noise; all figures are positive.
    assert all(v > 0 for v in r["ms_per_behaviour"].values())
    assert r["trials_per_s"] > 0
    if r["anchor"] is not None:
        report.append("physics bench (one run, noisy): us per substep afford / anchor at 10 ms: "
                      + ", ".join(f"{n} objects {v:.2f}x" for n, v in r["ratio_us_per_substep_vs_anchor"].items()))


def test_bench_scan_json(tmp_path: Path, report: list[str]) -> None:
    out = tmp_path / "scan.json"
    assert main(["bench", "scan", "--repeats", "1", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    for n in ("10", "40"):
        s = r["scenes"][n]
        assert {"afford_ms", "ode_ms", "embree_ms"} <= set(s)
        assert s["afford_ms"] < s["ode_ms"]  # an exact caster that exploits the scan beats one ray at a time
    ratios = [f"{n} objects {s['afford_vs_ode']:.0f}x, vs Embree {s['afford_vs_embree']:.1f}x"
              for n, s in r["scenes"].items()]
    report.append("scan bench (one run, noisy): afford vs ODE " + "; ".join(ratios))
    anchor = r["anchor"]
    if anchor is not None and "skipped" not in anchor:
        for n in ("10", "40"):
            assert anchor[n]["embree16_ms"] > 0 and anchor[n]["ode_ms"] > anchor[n]["embree16_ms"]
        report.append("scan bench: afford vs the raybench anchor's coherent Embree (rtcIntersect16), same run: "
                      + ", ".join(f"{n} objects {s['afford_vs_anchor_embree16']:.2f}x" for n, s in r["scenes"].items()))


def test_bench_features_json(tmp_path: Path) -> None:
    out = tmp_path / "features.json"
    assert main(["bench", "features", "--repeats", "1", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert {"afford_full_ms", "afford_relevant_ms", "numpy_ms"} <= set(r)
    assert r["afford_relevant_ms"] < r["afford_full_ms"]  # 45 of 900 grids cost a fraction of all


def test_failures_are_one_line_with_the_right_exit_code(tmp_path: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """What the file system refuses is named (exit 2); a failed simulation is exit 1; Ctrl-C says
    how to resume (exit 130); never a traceback."""
    import afford.cli.parser as parser  # where build_parser finds each command
    from afford._core import SimulationError

    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main(["behaviours", "--json", str(blocker / "b.json")]) == 2  # a folder that is a file
    err = capsys.readouterr().err
    assert err.startswith("afford behaviours: error:") and str(blocker) in err and err.count("\n") == 1
    assert "Traceback" not in err

    def interrupted(args) -> int:  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    def exploded(args) -> int:  # type: ignore[no-untyped-def]
        raise SimulationError("the solver diverged")

    monkeypatch.setattr(parser, "cmd_behaviours", interrupted)
    assert main(["behaviours"]) == 130
    # Only explore resumes from its commits; other commands say that nothing was kept.
    assert capsys.readouterr().err == "afford behaviours: interrupted; nothing was kept\n"
    monkeypatch.setattr(parser, "cmd_behaviours", exploded)
    assert main(["behaviours"]) == 1
    assert capsys.readouterr().err == "afford behaviours: error: the simulation failed: the solver diverged\n"


def test_non_utf8_names_empty_values_and_seeds_out_of_range_are_refused_in_one_line(tmp_path: Path) -> None:
    """A file name of other bytes used to segfault the image writer (scan --png, navigate --out) or
    end in a pybind11 traceback (scan --world, view); an empty value silently meant the default;
    --seed -1 or 2^64 ended in a TypeError."""
    import os
    import subprocess
    import sys

    bad = os.fsencode(tmp_path) + b"/caf\xe9.png"  # Latin-1, not UTF-8
    cases = [[b"scan", b"--png", bad], [b"scan", b"--world", bad, b"--png", os.fsencode(tmp_path / "s.png")],
             [b"navigate", b"complex", b"--out", os.fsencode(tmp_path) + b"/\xff\xfe"],
             [b"view", bad, b"--html", os.fsencode(tmp_path / "v.html"), b"--no-open"],
             [b"explore", b"--trials", b"3", b"--out", os.fsencode(tmp_path / "e.zarr"), b"--behaviours", b""],
             [b"explore", b"--trials", b"3", b"--out", os.fsencode(tmp_path / "e.zarr"), b"--scheduler", b""],
             [b"learn", os.fsencode(tmp_path / "s.zarr"), b"--out", os.fsencode(tmp_path / "m"), b"--penalties", b""],
             [b"scan", b"--seed", b"-1", b"--png", os.fsencode(tmp_path / "s.png")],
             [b"navigate", b"complex", b"--seed", str(2**64).encode(), b"--out", os.fsencode(tmp_path / "n")]]
    for argv in cases:
        done = subprocess.run([os.fsencode(sys.executable), b"-m", b"afford.cli", *argv], capture_output=True,
                              timeout=120)
        err = done.stderr.decode("utf-8", "replace").strip()
        assert done.returncode == 2, (argv, done.returncode, err)
        assert len(err.splitlines()) == 1 and "Traceback" not in err, (argv, err)
        assert ("is not UTF-8" in err or "is empty" in err or "--seed must be an integer 0 .. 2^63 - 1" in err), err
    assert not (tmp_path / "e.zarr").exists() and not (tmp_path / "n").exists()


def test_the_command_line_page_states_the_bounds_the_command_line_checks() -> None:
    from afford import cli
    from afford.exploration.runner import MAX_WORKERS_PER_CORE

    text = " ".join((Path(__file__).resolve().parents[2] / "docs" / "guide" / "cli.md").read_text().split())
    assert f"`--jobs` take 1 to {MAX_WORKERS_PER_CORE} per core" in text
    assert cli.MAX_SEED == 2**63 - 1 and "`--seed` 0 to 2^63 − 1" in text
    assert f"`--steps` 1 to {cli.MAX_STEPS:,}" in text
    assert f"`experiment systematic --size` 2 to {cli.MAX_SYSTEMATIC_SIZE}" in text
    lo, hi = cli.BODY_SCALES
    assert f"`experiment body-scaling --scales` {lo:g} to {hi:g} and its `--trials` 1 to {cli.MAX_BODY_TRIALS:,}" \
        in text
    assert "`experiment criterion --fractions` each above 0 and at most 1" in text  # afford.cli.studies._criterion


def test_options_of_another_experiment_and_pictures_not_png_are_refused_before_work(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """The CLI fuzzer's findings: `experiment systematic --scales 1e9` simulated (the option was
    body-scaling's, checked only there), `scan --png x.json` ended in OpenCV's traceback ("could not
    find a writer"), and `bench all --readme missing` ran its suites before failing."""
    for argv, said in (
            (["experiment", "systematic", "complex", "--out", str(tmp_path / "o"), "--scales", "1e9"],
             "--scales must each be 0.25 .. 4"),
            (["experiment", "apertures", "complex", "--out", str(tmp_path / "o"), "--trials", "0"],
             "--trials must be 1 .. 50,000"),
            (["scan", "--png", str(tmp_path / "x.json")], "must end in .png"),
            (["scan", "--png", str(tmp_path / "x.png"), "--footprint-png", "/dev/zero"], "must end in .png"),
            (["bench", "all", "--readme", str(tmp_path / "missing.md")], "--readme"),
            (["bench", "learn", "--sizes", "8,x"], "--sizes must be comma-separated integers")):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert said in err and len(err.strip().splitlines()) == 1, (argv, err)
    assert not (tmp_path / "o").exists() and not list(tmp_path.glob("*.png"))


def _command_script(body: str) -> str:
    """Python that runs ``afford behaviours`` as the command does (supervised), its work replaced by
    ``body`` (indented for a function of ``args``)."""
    return ("import sys\nfrom afford import cli\nimport afford.cli.parser as parser\n"
            "def work(args):\n" + body +
            "parser.cmd_behaviours = work\nsys.exit(cli.main(['behaviours'], supervise=True))\n")


def test_a_reader_that_leaves_the_pipe_early_is_no_error() -> None:
    """`afford ... | head` used to end "error: [Errno 32] Broken pipe" (exit 2). A command whose
    output outgrows the pipe's buffer meets the reader's leaving on a write."""
    import os
    import subprocess
    import sys

    script = _command_script("    for i in range(200000):\n        print('line', i)\n    return 0\n")
    done = subprocess.run(f"'{sys.executable}' -c \"$SCRIPT\" | head -c 5; echo \" rc=${{PIPESTATUS[0]}}\"",
                          shell=True, executable="/bin/bash", capture_output=True, text=True, timeout=120,
                          env={**os.environ, "SCRIPT": script})
    assert done.stdout == "line  rc=0\n" and done.stderr == "", (done.stdout, done.stderr)


def _supervised_run(body: str, signum: int,
                    after_s: float) -> tuple[subprocess.CompletedProcess[str], float, list[int]]:
    """``_command_script(body)`` started with SIGINT's default disposition (as from a terminal,
    whatever the test runner's is: a background job's is ignored); ``signum`` sent to the
    command's process ``after_s`` after ``body`` printed "started". Returns the run, the seconds
    from the signal to its end, and the processes of its child's group still alive afterwards."""
    import signal
    import time

    proc = subprocess.Popen([sys.executable, "-c", _command_script(body)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout is not None
    assert proc.stdout.readline() == "started\n"
    time.sleep(after_s)
    children = [int(p) for p in Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()]
    proc.send_signal(signum)
    t = time.perf_counter()
    try:
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    waited = time.perf_counter() - t
    left = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if children and int(fields[2]) == children[0] and fields[0] != "Z":
                left.append(int(entry.name))
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), waited, left


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the supervisor is Linux's (PR_SET_PDEATHSIG)")
def test_ctrl_c_ends_a_command_inside_a_fit_that_holds_the_gil() -> None:
    """liblinear holds the GIL while it fits, so Python's SIGINT handler waited for the fit: `afford
    learn --jobs 1` could not be interrupted. The supervised command passes the interrupt on and
    kills its child GRACE_S later; here the fit would run for minutes."""
    import signal

    from afford.cli.supervise import GRACE_S

    fit = ("    import numpy as np\n    from sklearn.svm import LinearSVC\n"
           "    rng = np.random.default_rng(0)\n    X = rng.normal(size=(4000, 300))\n"
           "    y = rng.integers(0, 2, 4000)\n    print('started', flush=True)\n"
           "    LinearSVC(C=1e6, tol=1e-12, max_iter=10**9, dual=True).fit(X, y)\n    return 0\n")
    for signum in (signal.SIGINT, signal.SIGTERM):
        done, waited, left = _supervised_run(fit, signum, after_s=1.0)
        assert done.returncode == 130, (done.returncode, done.stderr)
        assert done.stderr == "afford behaviours: interrupted; nothing was kept\n", done.stderr
        assert GRACE_S <= waited < GRACE_S + 5, waited  # killed after the grace period, not after the fit
        assert left == [], left


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the supervisor is Linux's (PR_SET_PDEATHSIG)")
def test_a_supervised_command_that_can_answer_says_so_itself_and_a_crash_is_named() -> None:
    """In Python code the child answers the interrupt itself at once (what it kept is its to say);
    a child that died of a signal is one line and the shell's 128 + signal, never a silent 0."""
    import signal

    sleeps = "    import time\n    print('started', flush=True)\n    time.sleep(60)\n    return 0\n"
    done, waited, _ = _supervised_run(sleeps, signal.SIGINT, 0.3)
    assert done.returncode == 130 and done.stderr == "afford behaviours: interrupted; nothing was kept\n"
    assert waited < 2.0, waited
    # Started with SIGINT ignored (a background job of a script), the command ignores it as any
    # program would, and SIGTERM still ends it.
    import time

    proc = subprocess.Popen([sys.executable, "-c", _command_script(sleeps)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        assert proc.stdout is not None and proc.stdout.readline() == "started\n"
        proc.send_signal(signal.SIGINT)
        time.sleep(1.0)
        assert proc.poll() is None, "an ignored SIGINT ended the command"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130 and err == "afford behaviours: interrupted; nothing was kept\n", err
    crash = "    import os, signal\n    os.kill(os.getpid(), signal.SIGSEGV)\n    return 0\n"
    done = subprocess.run([sys.executable, "-c", _command_script(crash)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 128 + signal.SIGSEGV, done.returncode
    assert done.stderr.startswith("afford behaviours: error: the run died of SIGSEGV") and done.stderr.count("\n") == 1


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the supervisor is Linux's (PR_SET_PDEATHSIG)")
def test_a_command_that_fitted_on_worker_processes_ends_with_its_work() -> None:
    """`afford learn --jobs 2 | tail` used to end 5 minutes after its work: joblib's reusable workers
    idled on for their 300 s timeout holding the pipe open (the child's os._exit skipped what ends
    them), then its resource tracker warned of leaked semaphores and shared-memory folders. The
    supervised child now ends its pools and runs the exit handlers it registered (not its parent's):
    the pipe closes with the work, nothing is said, nothing is left in /dev/shm."""
    import os
    import time

    # Arrays over joblib's 1 MB reach the workers memory-mapped from a folder in /dev/shm, as the
    # SVM fits' do (afford.learning.search.parallel_fits); two Parallel runs, as a search has many.
    work = ("    import os, numpy as np\n    from joblib import Parallel, delayed\n"
            "    X = np.ones((400, 1000))\n"
            "    for _ in range(2):\n"
            "        Parallel(n_jobs=2, prefer='processes', max_nbytes='1M')(delayed(np.sum)(X) for _ in range(4))\n"
            "    print('pid', os.getpid(), flush=True)\n    return 0\n")
    t = time.perf_counter()
    script = _command_script(work)
    done = subprocess.run(f"'{sys.executable}' -c \"$SCRIPT\" 2>&1 | cat", shell=True, executable="/bin/bash",
                          capture_output=True, text=True, timeout=200, env={**os.environ, "SCRIPT": script})
    seconds = time.perf_counter() - t
    lines = done.stdout.splitlines()
    assert len(lines) == 1 and lines[0].startswith("pid "), done.stdout  # no resource_tracker warning
    assert seconds < 60, seconds  # joblib's workers would have held the pipe for 300 s
    child = lines[0].split()[1]
    shm = Path("/dev/shm")
    if shm.is_dir():
        assert not [p.name for p in shm.iterdir() if f"_{child}_" in p.name or f"-{child}-" in p.name]
