"""The ``afford`` command line."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn


def _write_json(path: str | None, payload: Any) -> None:
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(payload, indent=2) + "\n")


#: Arguments that name a file afford writes, and commands whose --out is a folder it writes into.
_FILE_OUTPUTS = ("json", "png", "picture", "footprint_png", "html", "references_json")
_PNG_OUTPUTS = ("png", "picture", "footprint_png")
_FOLDER_OUT = ("demo", "learn", "navigate", "evaluate", "experiment", "reproduce")


#: Seeds reach the core as unsigned 64-bit integers and numpy's generators; 0 .. 2^63 - 1 fits both.
MAX_SEED = 2**63 - 1
#: The most steps a navigation or evaluation run takes (each keeps its pose and decision).
MAX_STEPS = 100_000
#: systematic: the most configurations per side of each grid (size^2 simulations per sweep; the
#: thesis's is 9).
MAX_SYSTEMATIC_SIZE = 50
#: body-scaling: the width scales of Kurt3D a robot may have (its wheels and scanner must still fit
#: the worlds' geometry).
BODY_SCALES = (0.25, 4.0)
#: body-scaling: the most complex trials each robot explores (and learns from in memory).
MAX_BODY_TRIALS = 50_000


def _check_counts(args: argparse.Namespace) -> None:
    """Every command's --workers (processes) and --jobs (threads or processes; -1 every core) in
    1 .. MAX_WORKERS_PER_CORE x the cores, and its --seed in 0 .. MAX_SEED, checked before any work
    starts."""
    from afford.exploration.runner import check_workers

    seed = getattr(args, "seed", None)
    if seed is not None and not 0 <= seed <= MAX_SEED:
        raise ValueError(f"--seed must be an integer 0 .. 2^63 - 1, got {seed}")
    steps = getattr(args, "steps", None)
    if steps is not None and not 1 <= steps <= MAX_STEPS:
        raise ValueError(f"--steps must be an integer 1 .. {MAX_STEPS:,}, got {steps}")

    if getattr(args, "workers", None) is not None:
        check_workers(args.workers, "--workers")
    jobs = getattr(args, "jobs", None)
    if jobs is not None and jobs != -1:
        check_workers(jobs, "--jobs (or -1: every core)")


def _check_text(args: argparse.Namespace) -> None:
    """Every string argument is UTF-8 and not empty: a file name of other bytes (which Python
    carries as surrogates) would reach image writers and bindings that cannot take it, and an
    empty value is not the default."""
    for name, value in vars(args).items():
        if not isinstance(value, str) or name in ("func", "command"):
            continue
        flag = "--" + name.replace("_", "-")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            shown = value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
            raise ValueError(f"{flag if name not in _POSITIONAL else name} {shown!r} is not UTF-8: afford reads and "
                             "writes file names and values as UTF-8; rename it") from None
        if not value.strip():
            raise ValueError(f"{flag if name not in _POSITIONAL else name} is empty: give a value, or leave the "
                             "option out for its default")


#: Arguments given without a flag (named as such in messages).
_POSITIONAL = ("model", "name", "scan", "source", "store", "suite", "target")


def _check_outputs(args: argparse.Namespace) -> None:
    """Every output path is checked before any work: an error after an hour of learning loses it."""

    def writable(path: Path, flag: str, folder: bool) -> None:
        if folder and path.exists() and not path.is_dir():
            raise ValueError(f"{flag} {path} is a file: expected a folder to write into")
        if not folder and path.is_dir():
            raise ValueError(f"{flag} {path} is a folder: expected the path of a file to write")
        ancestor = path if folder else path.parent
        while not ancestor.exists():
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise ValueError(f"{flag} {path}: {ancestor} is a file, so nothing can be written under it")
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise PermissionError(f"{flag} {path}: {ancestor} is not writable")

    for name in _FILE_OUTPUTS:
        if getattr(args, name, None):
            flag = "--" + name.replace("_", "-")
            writable(Path(getattr(args, name)), flag, folder=False)
            if name in _PNG_OUTPUTS:
                from afford.range_images import png_path

                png_path(getattr(args, name), f"{flag} picture")  # the writers' own check, before any work
    if args.command in _FOLDER_OUT and getattr(args, "out", None):
        writable(Path(args.out), "--out", folder=True)


def _demo(args: argparse.Namespace) -> int:
    from afford.demo import rows_as_json, run_demo

    text, rows = run_demo(args.world, args.picture)
    print(text)
    payload: dict[str, Any] = {"world": args.world, "behaviours": rows_as_json(rows)}
    if not args.only_behaviours:
        from afford.reproduce import Sizes, run, summary

        print("\nNow the whole of chapter 6 at a small size: explore, learn, generalise, navigate, apertures ...",
              flush=True)
        results = run(args.out, Sizes.quick(), progress=False)
        print("\n" + summary(results, args.out))
        payload["reproduction"] = {"out": args.out, "seconds": results["seconds"]}
    _write_json(args.json, payload)
    return 0


def _behaviours(args: argparse.Namespace) -> int:
    from afford.demo import behaviour_rows, format_table, rows_as_json
    from afford.worlds import load_world

    rows = behaviour_rows(load_world("empty_arena"))
    print("Free-space displacement of each behaviour next to Table 5.1 (the empty arena; d2 left-positive):")
    print(format_table(rows))
    _write_json(args.json, {"behaviours": rows_as_json(rows)})
    return 0


def _scan(args: argparse.Namespace) -> int:
    from afford._core import ScannerConfig
    from afford.range_images import save_range_image
    from afford.worlds import load_world

    world = load_world(args.world)
    config = ScannerConfig()
    config.seed = args.seed
    image = world.robot.scan(config)
    out = save_range_image(image, args.png, colour=args.colour)
    print(f"scanned {args.world}: {image.rows} x {image.cols} beams, written to {out}")
    if args.footprint:
        from afford._core import table_5_1
        from afford.range_images import footprint_grids, save_grid_overlay

        behaviours = {b.name: b for b in table_5_1()}
        if args.footprint not in behaviours:
            print(f"afford scan: error: --footprint must name a behaviour ({', '.join(behaviours)}), "
                  f"got {args.footprint!r}", file=sys.stderr)
            return 2
        grids = footprint_grids(behaviours[args.footprint], world.robot.description, config)
        target = Path(args.footprint_png) if args.footprint_png else out.with_name(f"{out.stem}_{args.footprint}.png")
        save_grid_overlay(image, grids, target)
        print(f"{len(grids)} grids see the ground {args.footprint} sweeps: overlay written to {target}")
    return 0


def _explore(args: argparse.Namespace) -> int:

    from afford.exploration import TrialConfig, format_summary, run_trials
    from afford.exploration.runner import dask_client

    if args.trials < 1:
        raise ValueError(f"--trials must be at least 1, got {args.trials}")
    if args.workers is not None and args.scheduler:
        raise ValueError("--workers is for local processes; a Dask cluster (--scheduler) has its own workers")
    categories = tuple(c.strip() for c in args.categories.split(",")) if args.categories is not None else None
    if categories is not None and not any(categories):
        raise ValueError("--categories must name at least one category (default: all four)")
    chosen = {"behaviours": tuple(b.strip() for b in args.behaviours.split(","))} if args.behaviours else {}
    config = TrialConfig.named(args.env, categories=categories, shortcuts=not args.no_shortcuts,
                               save_range_images=args.save_range_images, **chosen)
    out = Path(args.out)
    if out.exists() and not (out / "commits.log").exists():
        raise ValueError(f"{out} exists and is not an exploration store: refusing to write into it")
    executor = None
    client: Any = None
    if args.scheduler:
        import logging

        client = dask_client(args.scheduler)
        # Dask's client (and the tornado loop under it) logs each failed reconnection with a
        # traceback; the command answers in one line when the cluster goes away (below), so only
        # critical messages of those loggers (each configured on its own) are shown.
        for name in ["tornado", "asyncio", *logging.root.manager.loggerDict]:
            if name.split(".")[0] in ("distributed", "tornado", "asyncio"):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        executor = client.get_executor()
    from concurrent.futures import CancelledError

    try:
        summary = run_trials(config, args.trials, seed=args.seed, out=out, executor=executor, workers=args.workers,
                             chunk=args.chunk, progress=not args.quiet, repair=args.repair)
    except CancelledError:
        # A Dask scheduler that went away cancels every trial it held.
        raise ConnectionError(f"the Dask cluster at {args.scheduler} cancelled the trials (its scheduler or workers "
                              f"went away); {out} keeps every chunk it committed: rerun the same command to resume"
                              ) from None
    finally:
        if client is not None:
            try:
                client.close()
            except Exception:  # closing a client whose scheduler is gone may fail too; the run's error stands
                pass
    print(format_summary(summary))
    if args.json:
        _write_json(args.json, summary.to_json())
    return 0


def _verify(args: argparse.Namespace) -> int:
    from afford.exploration import Repository

    repo = Repository.open(args.store)
    found = repo.verify(progress=not args.quiet and sys.stderr.isatty())
    for p in found.problems:
        print(p)
    if found.torn:
        print(f"{args.store}/commits.log ends in a torn line: a commit cut short, which is no commit (the next "
              "afford explore discards it and computes that chunk)")
    checked = (f"{found.committed} committed chunks of {found.chunks} ({repo.n_trials:,} trials), "
               f"{len(repo.array_names())} arrays")
    if not found.digests:
        print(f"{args.store}: written by an older afford (schema version 1): its commits carry no digests, so only "
              f"the commit log was checked ({checked})")
    elif found.problems:
        n = len(found.problems)
        print(f"{args.store}: {n} problem{'s' if n > 1 else ''}; afford explore with the run's arguments and "
              "--repair computes the damaged chunks again")
    else:
        print(f"{args.store}: sound: {checked}, every digest matches")
    _write_json(args.json, {"store": args.store, "sound": found.sound, "problems": found.problems,
                            "committed_chunks": found.committed, "chunks": found.chunks, "digests": found.digests,
                            "torn_commit": found.torn})
    return 0 if found.sound else 1


def _learn(args: argparse.Namespace) -> int:
    from afford.exploration import Repository
    from afford.learning.runner import learn_repository, write_report

    repo = Repository.open(args.store)
    held = [p for p in (Path(args.out) / "model.json", Path(args.out) / "model" / "model.json") if p.exists()]
    if held and not args.overwrite:
        raise ValueError(f"{args.out} holds a model already ({held[0]}): pass --overwrite to replace it, or choose "
                         "another --out")
    behaviours = [b.strip() for b in args.behaviours.split(",")] if args.behaviours else None
    compare: bool | list[str] = False if args.no_compare or args.compare == "none" else (
        True if args.compare == "all" else [b.strip() for b in args.compare.split(",")])
    if args.samples is not None and args.samples < 1:
        raise ValueError(f"--samples must be at least 1, got {args.samples}")
    progress = not args.quiet and (args.progress or sys.stderr.isatty())
    from afford.learning.search import DEFAULT_CS, DEFAULT_PENALTIES

    try:
        Cs = tuple(float(v) for v in args.C.split(",")) if args.C else DEFAULT_CS
    except ValueError as e:
        raise ValueError(f"--C must be comma-separated numbers, got {args.C!r}") from e
    penalties = tuple(p.strip() for p in args.penalties.split(",")) if args.penalties else DEFAULT_PENALTIES
    from afford.learning.classifier import check_svm_grid

    check_svm_grid(Cs, penalties)  # before the store is read
    from afford.learning.model import KERNELS
    from afford.learning.search import DEFAULT_KERNEL, RBFGrid

    args.kernel = args.kernel if args.kernel is not None else DEFAULT_KERNEL
    if args.kernel not in KERNELS:
        raise ValueError(f"--kernel must be one of {', '.join(KERNELS)}, got {args.kernel!r}")
    grid = RBFGrid()
    try:
        grid = RBFGrid(Cs=tuple(float(v) for v in args.kernel_C.split(",")) if args.kernel_C else grid.Cs,
                       gammas=tuple(float(v) for v in args.gammas.split(",")) if args.gammas else grid.gammas)
    except ValueError as e:
        what = "are not comma-separated numbers" if "could not convert" in str(e) else f"are refused: {e}"
        raise ValueError(f"--kernel-C {args.kernel_C or '(default)'} / --gammas {args.gammas or '(default)'} {what}"
                         ) from None
    if (args.kernel_C or args.gammas) and args.kernel != "rbf":
        raise ValueError("--kernel-C and --gammas set the RBF kernel's search: pass --kernel rbf with them")
    try:
        curve = tuple(float(v) for v in args.curve.split(",")) if args.curve and args.curve != "none" else ()
    except ValueError:
        raise ValueError(f"--curve must be comma-separated fractions in (0, 1) or none, got {args.curve!r}") from None
    if any(not 0 < f < 1 for f in curve):
        raise ValueError(f"--curve must be fractions in (0, 1) of the training trials, got {args.curve!r}")
    if args.noise_trials < 0:
        raise ValueError(f"--noise-trials must be >= 0, got {args.noise_trials}")
    try:
        model, results = learn_repository(repo, behaviours, n_train=args.train, n_test=args.test, n_jobs=args.jobs,
                                          seed=args.seed, compare=compare, progress=progress,
                                          n_samples=args.samples, Cs=Cs, penalties=penalties, curve=curve,
                                          noise_trials=args.noise_trials, mirror=not args.no_mirror,
                                          clean=not args.no_clean, kernel=args.kernel, rbf=grid)
    except KeyError as e:
        raise ValueError(str(e).strip("'\"")) from e
    model.info["command"] = results["command"] = " ".join(["afford", *args.argv])
    out = write_report(model, results, args.out)
    beside = any("linear" in r for r in results["behaviours"].values())
    print(f"{'behaviour':20s} {'test acc':>9s} {'majority':>9s} {'tau':>8s} {'SVM':>18s} {'relevant':>9s}"
          + (f" {'linear SVM':>11s}" if beside else ""))
    for name, r in results["behaviours"].items():
        acc = f"{r['test_accuracy']:.1%}" if r["test_accuracy"] is not None else "-"
        base = f"{r['majority_baseline']:.1%}" if r["majority_baseline"] is not None else "-"
        svm = (f"{r['penalty'].upper()} C={r['C']:g}" if r["kernel"] == "linear"
               else f"RBF C={r['C']:g} g={r['gamma'] * r['n_relevant']:g}/n")
        lin = f" {r['linear']['test_accuracy']:>11.1%}" if "linear" in r else ""
        print(f"{name:20s} {acc:>9s} {base:>9s} {r['tau']:8.4g} {svm:>18s} {r['n_relevant']:9d}{lin}")
    print("stages: " + ", ".join(f"{k} {r['seconds']:.1f} s" for k, r in results["stages"].items())
          + f"; peak memory {results['peak_rss_mb']:,.0f} MB")
    print("learned from the trials and their mirror images (--no-mirror: from the trials alone)" if results["mirror"]
          else "learned from the trials alone, without their mirror images")
    clean = results.get("clean") or {}
    if clean.get("learned"):
        print("clean (touching nothing that stays put), held out: " + ", ".join(
            f"{n} {c['test_accuracy']:.1%}" if c["test_accuracy"] is not None else f"{n} -"
            for n, c in clean["behaviours"].items()))
    elif clean:
        print(f"no clean models: {clean['why']}")
    print(f"model, report and figure written to {out}")
    if args.json:
        _write_json(args.json, results)
    return 0


def _navigate(args: argparse.Namespace) -> int:
    from afford.execution.runner import format_results, navigate

    heading = None if args.heading_deg.lower() == "none" else float(args.heading_deg)
    from afford.execution.navigator import BACK_OFF_M
    from afford.execution.policies import MIN_PROBABILITY

    p = args.min_probability
    if p is not None and args.rule != "gate":
        raise ValueError("--min-probability is the threshold of --rule gate; the default rule weighs the "
                         "probabilities instead")
    try:
        min_probability = MIN_PROBABILITY if p is None else None if p.lower() == "none" else float(p)
    except ValueError:
        raise ValueError(f"--min-probability must be a number in (0, 1) or none, got {p!r}") from None
    options: dict[str, Any] = dict(heading_deg=heading, video=not args.no_video, progress=not args.quiet,
                                   online=not args.no_online, any_robot=args.any_robot,
                                   min_probability=min_probability, rule=args.rule,
                                   back_off_m=BACK_OFF_M if args.back_off is None else args.back_off)
    if args.seeds:
        from afford.execution.runner import navigate_seeds, seeds_table

        try:
            seeds = [int(v) for v in args.seeds.split(",")]
        except ValueError:
            raise ValueError(f"--seeds must be comma-separated integers, got {args.seeds!r}") from None
        many = navigate_seeds(args.model, args.world, args.steps, args.out, seeds, **options)
        print(seeds_table(many))
        print(f"each seed's pictures and results written to {args.out}/seed-N, the summary to {args.out}/results.json")
        _write_json(args.json, many)
        return 0
    results = navigate(args.model, args.world, args.steps, args.out, baseline=args.baseline, seed=args.seed,
                       **options)
    mismatch: Any = results.get("robot_mismatch")
    if mismatch:
        print(f"note: the model was learned with another robot or scanner ({', '.join(mismatch)} differ); "
              "--any-robot let it drive this one")
    print(format_results(results))
    print(f"trajectory picture, video and results written to {args.out}")
    _write_json(args.json, results)
    return 0


def _seed_list(text: str, option: str) -> list[int]:
    """Seeds as typed: comma-separated integers or ranges A-B (inclusive), e.g. 1001-1010,2001."""
    seeds: list[int] = []
    for part in text.split(","):
        lo, sep, hi = part.strip().partition("-")
        try:
            seeds.extend(range(int(lo), int(hi) + 1) if sep else [int(lo)])
        except ValueError:
            raise ValueError(f"{option} must be comma-separated integers or ranges A-B, got {text!r}") from None
    if not seeds or any(not 0 <= s < 2**31 for s in seeds):
        raise ValueError(f"{option} must name seeds in 0 .. 2^31 - 1, got {text!r}")
    return seeds


def _evaluate(args: argparse.Namespace) -> int:
    from afford.execution import evaluation
    from afford.execution.evaluation_report import evaluation_table

    if args.seeds and args.random:
        raise ValueError("give --seeds or --random, not both")
    if args.random is not None:
        if not 1 <= args.random <= 1000:
            raise ValueError(f"--random must be 1 .. 1000 rooms, got {args.random}")
        seeds, label = evaluation.random_seeds(args.random), "drawn at run time"
    elif args.seeds:
        seeds, label = _seed_list(args.seeds, "--seeds"), "named"
    else:
        if not 1 <= args.rooms <= len(evaluation.EVALUATION_SEEDS):
            raise ValueError(f"--rooms must be 1 .. {len(evaluation.EVALUATION_SEEDS)} (the committed rooms; "
                             f"--seeds or --random for others), got {args.rooms}")
        seeds, label = list(evaluation.EVALUATION_SEEDS[:args.rooms]), "committed"
    policies = [p.strip() for p in args.policies.split(",")]
    preferences = {k: v for k, v in (("reach", args.reach), ("failure_cost", args.failure_cost),
                                     ("min_success", args.min_success)) if v is not None}
    reuse = None
    if args.reuse:
        try:
            reuse = json.loads(Path(args.reuse).read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"--reuse {args.reuse} is not UTF-8 JSON: {e}") from None
        if not args.seeds and args.random is None and isinstance(reuse, dict):
            # The rooms of the evaluation reused, under its label (committed, or drawn at run time then).
            seeds = _seed_list(",".join(map(str, reuse.get("seeds") or [])), "--reuse's seeds")
            label = str(reuse.get("label", label))
    results = evaluation.evaluate(args.model, seeds, args.steps, args.out, policies=policies, workers=args.workers,
                                  progress=not args.quiet, pictures=not args.no_pictures,
                                  preferences=preferences or None, online=not args.no_online, label=label,
                                  reuse=reuse)
    print(evaluation_table(results))
    print(f"per-room results and pictures written to {args.out}")
    _write_json(args.json, results)
    return 0


def _experiment(args: argparse.Namespace) -> int:
    from afford.experiments import runner

    if args.name != "body-scaling" and args.source is None:
        raise ValueError(f"experiment {args.name} needs a source: "
                         f"{'a simple-environment store' if args.name == 'generalisation' else 'a model'}")
    # Every option checked, whichever experiment it is for, before any simulation.
    try:
        scales = [float(v) for v in args.scales.split(",")]
    except ValueError:
        raise ValueError(f"--scales must be comma-separated numbers, got {args.scales!r}") from None
    lo, hi = BODY_SCALES
    if any(not lo <= v <= hi for v in scales):  # NaN fails too
        raise ValueError(f"--scales must each be {lo:g} .. {hi:g} (a width scale of Kurt3D), got {args.scales}")
    if not 2 <= args.size <= MAX_SYSTEMATIC_SIZE:
        raise ValueError(f"--size must be 2 .. {MAX_SYSTEMATIC_SIZE} (size^2 simulations per sweep), got {args.size}")
    if not 1 <= args.trials <= MAX_BODY_TRIALS:
        raise ValueError(f"--trials must be 1 .. {MAX_BODY_TRIALS:,} trials per robot, got {args.trials}")
    if args.name == "body-scaling":
        from afford.experiments.body_scaling import format_table as body_table

        result = runner.body_scaling(args.out, scales, trials=args.trials, workers=args.workers, jobs=args.jobs,
                                     seed=args.seed, progress=not args.quiet)
        print(body_table(result))
    elif args.name == "systematic":
        result = runner.systematic(args.source, args.out, size=args.size, progress=not args.quiet,
                                   any_robot=args.any_robot)
        print(runner.format_systematic(result))
    elif args.name == "apertures":
        result = runner.apertures(args.source, args.out, progress=not args.quiet, any_robot=args.any_robot)
        print(runner.format_apertures(result))
    else:
        from afford.experiments.generalisation import format_table

        result = runner.generalisation(args.source, args.out, jobs=args.jobs, seed=args.seed, progress=not args.quiet)
        print(format_table(result))
    print(f"pictures and results written to {args.out}")
    _write_json(args.json, result)
    return 0


def _view(args: argparse.Namespace) -> int:
    from afford import viewer

    model = None
    if args.model:
        from afford.learning import AffordanceModel

        model = AffordanceModel.load(args.model)
    out = Path(args.html) if args.html else Path(tempfile.mkdtemp(prefix="afford-view-")) / "view.html"
    try:
        fig = viewer.figure(args.target, scan=args.scan, behaviour=args.behaviour, model=model, seed=args.seed,
                            trial=args.trial, max_frames=args.frames)
        viewer.save_html(fig, out)
    except ImportError as e:  # the viewer extra is missing
        print(f"afford view: error: {e}", file=sys.stderr)
        return 2
    print(f"3-D view written to {out} (one offline file: open it in any browser)")
    if not args.html and not args.no_open:
        import webbrowser

        webbrowser.open(out.resolve().as_uri())
    return 0


def _perceive(args: argparse.Namespace) -> int:
    from afford.learning import AffordanceModel
    from afford.scan_files import read_scan

    model = AffordanceModel.load(args.model)
    scan = read_scan(args.scan)
    try:
        mismatch = model.check_robot(None, scan.config, allow=args.any_robot) if model.info.get("scanner") else []
        if mismatch:
            print(f"note: the model was learned with another scanner ({', '.join(mismatch)} differ)")
        features = scan.features(model.layout)
    except ValueError as e:  # the image's geometry, shape or returns: name the file they are of
        raise ValueError(f"{args.scan}: {e}") from e
    afforded = {name: bool(v[0]) for name, v in model.predict(features).items()}
    for name, ok in afforded.items():
        print(f"{name:20s} {'afforded' if ok else 'not afforded'}")
    _write_json(args.json, {"scan": args.scan, "model": args.model, "afforded": afforded})
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from afford.reproduce import Sizes, run

    results = run(args.out, Sizes.quick() if args.quick else Sizes.full(), workers=args.workers, jobs=args.jobs,
                  seed=args.seed, progress=not args.quiet)
    print(f"chapter 6 reproduced in {results['seconds']['total'] / 60:.1f} min: {args.out}/report.md and "
          f"{args.out}/report.html")
    _write_json(args.json, {key: results[key] for key in ("seconds", "cpu_stolen", "sizes")})
    return 0


def _bench(args: argparse.Namespace) -> int:
    # Every argument checked before any suite runs (a suite takes minutes).
    if args.readme is not None and not Path(args.readme).is_file():
        raise ValueError(f"--readme {args.readme}: no such file (expected the README.md of a source checkout)")
    if args.anchors is not None and not Path(args.anchors).is_dir():
        raise ValueError(f"--anchors {args.anchors}: no such folder (expected the anchors' programs)")
    try:
        sizes = [int(v) for v in args.sizes.split(",")]
    except ValueError:
        raise ValueError(f"--sizes must be comma-separated integers, got {args.sizes!r}") from None
    if any(not 1 <= n <= 1_000_000 for n in sizes):
        raise ValueError(f"--sizes must each be 1 .. 1,000,000 training trials, got {args.sizes!r}")
    if not 1 <= args.trials <= 100_000:
        raise ValueError(f"--trials must be 1 .. 100,000, got {args.trials}")
    if not 0 <= args.agreement <= 100_000:
        raise ValueError(f"--agreement must be 0 .. 100,000 trials, got {args.agreement}")
    if not 1 <= args.repeats <= 1000:
        raise ValueError(f"--repeats must be 1 .. 1000, got {args.repeats}")
    from afford.bench import explore, features, kernels, learn, physics, relieff, scan, table, view

    def one(suite: str) -> dict[str, Any]:
        if suite == "kernels":
            result = kernels.run(progress=args.progress)
            print(kernels.format_result(result))
        elif suite == "learn":
            result = learn.run(store=args.store, sizes=sizes, unscaled=[n for n in sizes if n <= 4000],
                               progress=args.progress)
            print(learn.format_result(result))
        elif suite == "relieff":
            result = relieff.run()
            print(relieff.format_result(result))
        elif suite == "explore":
            result = explore.run(trials=args.trials, workers=args.workers, agreement=args.agreement, progress=True)
            print(explore.format_result(result))
        elif suite == "physics":
            result = physics.run(repeats=args.repeats, anchors=args.anchors)
            print(physics.format_result(result))
        elif suite == "scan":
            result = scan.run(repeats=args.repeats, anchors=args.anchors)
            print(scan.format_result(result))
        elif suite == "view":
            result = view.run(repeats=args.repeats)
            print(view.format_result(result))
        else:
            result = features.run(repeats=args.repeats)
            print(features.format_result(result))
        return result

    from afford.resources import machine

    if args.suite == "all":
        payload: dict[str, Any] = {s: one(s) for s in ("physics", "scan", "features", "explore", "relieff")}
    else:
        payload = one(args.suite)
    payload.setdefault("machine", machine())  # committed results name what they were measured on
    _write_json(args.json, payload)
    references = learn.references_payload(payload) if args.suite == "learn" else None
    if references is not None:
        _write_json(args.references_json, references)
    if args.readme:
        # The tables live on the documentation's pages (afford.docs.home finds each one's page).
        from afford.docs import write_block

        if args.suite == "kernels":
            written = [write_block(args.readme, "bench-kernels", kernels.markdown(payload))]
        elif references is not None:
            written = [write_block(args.readme, "bench-learn", learn.markdown(payload)),
                       write_block(args.readme, "bench-learn-references", learn.references_markdown(references))]
        else:
            written = [write_block(args.readme, "bench",
                                   table.markdown(payload if args.suite == "all" else {args.suite: payload}))]
        print(f"{args.suite}: regenerated the tables in {', '.join(sorted({str(p) for p in written}))}")
    return 0


def _docs(args: argparse.Namespace) -> int:
    from afford import docs

    if args.check:
        stale = docs.stale(args.readme)
        if stale:
            print(f"afford docs: {args.readme}: blocks differ from their results: {', '.join(stale)} "
                  "(run afford docs to regenerate them)", file=sys.stderr)
            return 1
        print(f"{args.readme}: every generated block matches its results")
        return 0
    changed = docs.regenerate(args.readme)
    root = Path(args.readme).parent
    where = [f"{name} ({docs.home(root, name).relative_to(root)})" for name in changed]
    print(f"regenerated {', '.join(where) if where else 'nothing (all blocks current)'}; pictures drawn")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose refusals are one line (the usage is what --help is for)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand (each a _Parser: add_subparsers takes its class)."""
    from afford import __version__

    parser = _Parser(prog="afford", description=__doc__)
    parser.add_argument("--version", action="version", version=f"afford {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="the seven behaviours in a world, then chapter 6 at a small size, summarised")
    demo.add_argument("--world", default="complex_arena", help="a shipped world's name or an XML file")
    demo.add_argument("--json", metavar="PATH", help="also write the table as JSON")
    demo.add_argument("--picture", metavar="PNG", help="also draw the paths top-down (free space beside the world)")
    demo.add_argument("--out", default="afford-demo", metavar="DIR", help="where the small reproduction goes")
    demo.add_argument("--only-behaviours", action="store_true",
                      help="only the seven behaviours (seconds), not the small reproduction (about two minutes)")
    demo.set_defaults(func=_demo)

    beh = sub.add_parser("behaviours", help="free-space displacement of each behaviour next to Table 5.1")
    beh.add_argument("--json", metavar="PATH")
    beh.set_defaults(func=_behaviours)

    scan = sub.add_parser("scan", help="a 720 x 720 laser scan of a world, written as a PNG range image")
    scan.add_argument("--world", default="complex_arena", help="a shipped world's name or an XML file")
    scan.add_argument("--png", required=True, metavar="PATH")
    scan.add_argument("--colour", action="store_true", help="a colour map instead of grey levels")
    scan.add_argument("--seed", type=int, default=0, help="seed of the range noise")
    scan.add_argument("--footprint", metavar="BEHAVIOUR",
                      help="also draw the grids that see the ground this behaviour's footprint sweeps")
    scan.add_argument("--footprint-png", metavar="PATH", help="where the overlay goes (default: beside --png)")
    scan.set_defaults(func=_scan)

    explore = sub.add_parser("explore", help="exploration trials (scan, then try every behaviour) into a Zarr store")
    explore.add_argument("--env", choices=["simple", "complex", "room"], default="complex",
                         help="Table 6.1's set-up (default: complex), or room: cluttered rooms like those the robot "
                              "drives through, the robot anywhere in them")
    explore.add_argument("--trials", type=int, required=True)
    explore.add_argument("--out", required=True, metavar="PATH", help="the Zarr store: created, or resumed")
    explore.add_argument("--seed", type=int, default=0, help="seed of the run (every trial's seed derives from it)")
    explore.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    explore.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler to run the trials on")
    explore.add_argument("--categories", metavar="LIST",
                         help="comma-separated object categories to draw from (default: all four)")
    explore.add_argument("--behaviours", metavar="LIST",
                         help="comma-separated behaviours each trial tries (default: move-forward alone in the simple "
                              "environment, all seven in the complex one, as in the thesis)")
    explore.add_argument("--save-range-images", action="store_true", help="also keep the 360 x 360 range images")
    explore.add_argument("--no-shortcuts", action="store_true", help="simulate every step of every behaviour")
    explore.add_argument("--chunk", type=int, default=16, help="trials written and committed together")
    explore.add_argument("--repair", action="store_true",
                         help="compute a damaged store's damaged chunks again (afford verify lists them)")
    explore.add_argument("--quiet", action="store_true", help="no progress bar")
    explore.add_argument("--json", metavar="PATH", help="also write the summary as JSON")
    explore.set_defaults(func=_explore)

    verify = sub.add_parser("verify", help="check every committed chunk of an exploration store against its digests")
    verify.add_argument("store", help="an exploration store (afford explore --out)")
    verify.add_argument("--quiet", action="store_true", help="no progress bar")
    verify.add_argument("--json", metavar="PATH", help="also write the findings as JSON")
    verify.set_defaults(func=_verify)

    learn = sub.add_parser("learn", help="ReliefF, tau and a linear SVM per behaviour from an exploration store")
    learn.add_argument("store", help="an exploration store (afford explore --out)")
    learn.add_argument("--out", required=True, metavar="DIR", help="where the model, report and figures go")
    learn.add_argument("--overwrite", action="store_true", help="replace a model already in --out")
    learn.add_argument("--curve", default="0.25,0.5", metavar="LIST|none",
                       help="the learning curve: also learn on these fractions of the training trials (default "
                            "0.25,0.5)")
    learn.add_argument("--noise-trials", type=int, default=40, metavar="N",
                       help="the noise ceiling: re-simulate the first N test trials under tiny perturbations "
                            "(default 40; 0: none)")
    learn.add_argument("--behaviours", metavar="LIST", help="comma-separated behaviours (default: all seven)")
    learn.add_argument("--train", type=int, help="training trials (default: two thirds); the rest test")
    learn.add_argument("--test", type=int, help="test trials (default: all the others)")
    learn.add_argument("--jobs", type=int, default=-1,
                       help="threads of the ReliefF kernel and processes of the SVM fits (default -1: every core)")
    learn.add_argument("--seed", type=int, default=0, help="seed of the split and the folds")
    learn.add_argument("--compare", default="move-forward", metavar="LIST",
                       help="behaviours whose classifiers are compared, on at most 2,000 training trials "
                            "(default move-forward; 'all' or 'none')")
    learn.add_argument("--no-compare", action="store_true", help="skip the comparison of classifiers")
    learn.add_argument("--C", metavar="LIST",
                       help="the SVM's C values the cross-validation tries (default: search.DEFAULT_CS)")
    learn.add_argument("--penalties", metavar="LIST",
                       help="the SVM's penalties it tries, l2 and/or l1 (default: search.DEFAULT_PENALTIES)")
    learn.add_argument("--kernel", metavar="linear|rbf",
                       help="the SVM's kernel: linear (the thesis's form) or rbf (a Gaussian kernel; its C and gamma "
                            "searched with tau, the linear SVMs reported beside it) (default: "
                            "afford.learning.search.DEFAULT_KERNEL, the one that won on held-out trials)")
    learn.add_argument("--kernel-C", metavar="LIST",
                       help="with --kernel rbf: the C values tried (default: search.RBFGrid's)")
    learn.add_argument("--gammas", metavar="LIST",
                       help="with --kernel rbf: the gammas tried, in units of 1/(relevant features) (default: "
                            "search.RBFGrid's)")
    learn.add_argument("--no-clean", action="store_true",
                       help="learn success alone, not whether each behaviour touches nothing that stays put")
    learn.add_argument("--no-mirror", action="store_true",
                       help="learn from the trials alone, not also from their mirror images (the robot's left-right "
                            "symmetry: afford.learning.symmetry)")
    learn.add_argument("--samples", type=int, metavar="M",
                       help="ReliefF samples M trials (Algorithm 2's m; default all, each once)")
    learn.add_argument("--progress", action="store_true",
                       help="show the stages' progress bars with the time left (default: when on a terminal)")
    learn.add_argument("--quiet", action="store_true", help="no progress bars")
    learn.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    learn.set_defaults(func=_learn)

    nav = sub.add_parser("navigate", help="execution mode: drive through a world choosing afforded behaviours")
    nav.add_argument("model", help="a model folder (afford learn --out DIR/model) or a shipped model: complex")
    nav.add_argument("--world", default="cluttered_room", help="a shipped world's name or an XML file")
    nav.add_argument("--steps", type=int, default=60, help="decisions to take")
    nav.add_argument("--out", required=True, metavar="DIR", help="where the picture, videos and results go")
    nav.add_argument("--baseline", action="store_true", help="also run the obstacle-avoidance baseline")
    nav.add_argument("--seed", type=int, default=0, help="seed of the random turns and the scanner noise")
    nav.add_argument("--heading-deg", default="0", metavar="DEG",
                     help="preferred world heading in degrees, or 'none' for straight on (default 0: +x)")
    nav.add_argument("--no-video", action="store_true", help="skip the MP4 videos")
    # The defaults are execution's MIN_PROBABILITY and BACK_OFF_M (not imported here: the parser
    # stays light); a test keeps these help texts equal to them.
    nav.add_argument("--seeds", metavar="LIST",
                     help="one run with the baseline per seed (comma-separated), and how they meet the goals")
    nav.add_argument("--rule", choices=["expected", "gate"], default="expected",
                     help="how the learned policy chooses: by expected progress along the heading (default), or "
                          "the first behaviour in the heading's order it is sure enough of (--min-probability)")
    nav.add_argument("--min-probability", metavar="P|none",
                     help="with --rule gate: act on a behaviour from this calibrated probability of success (default "
                          "0.9; none: the SVM's sign, as the thesis)")
    nav.add_argument("--back-off", type=float, metavar="M",
                     help="metres backed off after a failed behaviour (default 0.15; 0: as the thesis)")
    nav.add_argument("--any-robot", action="store_true",
                     help="drive with a model learned for another robot or scanner (the results name what differs)")
    nav.add_argument("--no-online", action="store_true",
                     help="the learned policy does not learn from the behaviours it called afforded that failed")
    nav.add_argument("--quiet", action="store_true", help="no progress bar")
    nav.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    nav.set_defaults(func=_navigate)

    ev = sub.add_parser("evaluate", help="a policy through many rooms on a patrol, beside the baseline and the oracle")
    ev.add_argument("model", help="a model folder (afford learn --out DIR/model) or a shipped model: complex")
    ev.add_argument("--rooms", type=int, default=20, help="how many of the committed rooms (default all 20)")
    ev.add_argument("--seeds", metavar="LIST", help="room seeds instead, e.g. 2001-2010 (cluttered_room(seed))")
    ev.add_argument("--random", type=int, metavar="N", help="N rooms of seeds drawn at run time instead")
    ev.add_argument("--steps", type=int, default=200, help="steps per room and policy (default 200)")
    ev.add_argument("--policies", default="learned,baseline,oracle",
                    help="comma-separated: learned, baseline, oracle (default all three)")
    ev.add_argument("--out", required=True, metavar="DIR", help="where results.json and room-SEED.png go")
    ev.add_argument("--workers", type=int, help="worker processes (default: every core)")
    ev.add_argument("--failure-cost", type=float, metavar="M",
                    help="metres a failed or unclean behaviour costs the expected-progress rule")
    ev.add_argument("--reach", type=float, metavar="M", help="metres facing the heading is worth to the rule")
    ev.add_argument("--min-success", type=float, metavar="P", help="the least P(success) the rule considers")
    ev.add_argument("--no-online", action="store_true", help="the learned policy does not learn from its mistakes")
    ev.add_argument("--reuse", metavar="RESULTS",
                    help="take the runs of the baseline and the oracle (which do not read the model) not named in "
                         "--policies from an earlier results.json of the same steps and preferences; without --seeds "
                         "or --random, its rooms")
    ev.add_argument("--no-pictures", action="store_true", help="skip the per-room pictures")
    ev.add_argument("--quiet", action="store_true", help="no progress bar")
    ev.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    ev.set_defaults(func=_evaluate)

    exp = sub.add_parser("experiment", help="chapter 6's experiments: predicted beside simulated outcomes")
    exp.add_argument("name", choices=["systematic", "apertures", "generalisation", "body-scaling"],
                     help="systematic: the sweeps of 6.4 (Figures 6.7-6.12); apertures: gap widths (Figure 6.17); "
                          "generalisation: Table 6.4's 16 training cases; body-scaling: robots of other widths "
                          "learn from scratch and face the gaps")
    exp.add_argument("source", nargs="?", help="systematic, apertures: a model folder or a shipped model (complex); "
                                               "generalisation: a simple-environment store (afford explore --env "
                                               "simple); body-scaling: none")
    exp.add_argument("--out", required=True, metavar="DIR", help="where the pictures and results go")
    exp.add_argument("--size", type=int, default=9, help="systematic: configurations per side of each grid")
    exp.add_argument("--jobs", type=int, default=1, help="generalisation: threads of the ReliefF kernel")
    exp.add_argument("--seed", type=int, default=0, help="generalisation, body-scaling: seed of the splits and folds")
    exp.add_argument("--scales", default="0.7,1,1.4", help="body-scaling: width scales of Kurt3D, comma-separated")
    exp.add_argument("--trials", type=int, default=1000, help="body-scaling: complex trials each robot explores")
    exp.add_argument("--workers", type=int, help="body-scaling: exploration worker processes (default: every core)")
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.add_argument("--any-robot", action="store_true",
                     help="systematic, apertures: use a model learned with another robot or scanner than Kurt3D's")
    exp.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    exp.set_defaults(func=_experiment)

    view = sub.add_parser("view", help="a 3-D view of a world, its scan, an exploration trial or a navigation run")
    view.add_argument("target", help="a shipped world name or XML file, an exploration store (with --trial) or "
                                     "the folder afford navigate --out wrote")
    view.add_argument("--scan", action="store_true", help="world: the scan as a point cloud beside the range image")
    view.add_argument("--behaviour", help="world: highlight the points in this behaviour's grids (implies --scan)")
    view.add_argument("--model", help="with --behaviour: its relevant grids from this model (default: the "
                                      "footprint grids of geometry)")
    view.add_argument("--trial", type=int, default=0, help="store: the trial to show (default %(default)s)")
    view.add_argument("--seed", type=int, default=0, help="world --scan: the scanner noise seed")
    view.add_argument("--frames", type=int, default=200,
                      help="run: at most this many slider positions, every k-th control step (default %(default)s; "
                           "every control step is in replay.json)")
    view.add_argument("--html", metavar="FILE", help="write the view to this offline HTML file (and do not open it)")
    view.add_argument("--no-open", action="store_true", help="do not open the view in a browser")
    view.set_defaults(func=_view)

    per = sub.add_parser("perceive", help="which behaviours a range image from a file affords (real scans)")
    per.add_argument("model", help="a model folder or a shipped model: complex")
    per.add_argument("scan", help="a .npy of metres, a 16-bit .png of millimetres or an organised .pcd (720 x 720, "
                                  "Kurt3D's geometry: see afford.scan_files)")
    per.add_argument("--any-robot", action="store_true", help="judge with a model learned for another scanner")
    per.add_argument("--json", metavar="PATH", help="also write the answers as JSON")
    per.set_defaults(func=_perceive)

    rep = sub.add_parser("reproduce", help="chapter 6 end to end: every table and figure beside the thesis's")
    rep.add_argument("--out", default="reproduction", metavar="DIR", help="where every stage and the report go")
    rep.add_argument("--quick", action="store_true", help="the same pipeline at small sizes (a few minutes)")
    rep.add_argument("--workers", type=int, help="exploration worker processes (default: every core)")
    rep.add_argument("--jobs", type=int, default=-1, help="ReliefF threads (-1: every core)")
    rep.add_argument("--seed", type=int, default=0)
    rep.add_argument("--quiet", action="store_true", help="no progress bars")
    rep.add_argument("--json", metavar="PATH", help="also write the stage times as JSON")
    rep.set_defaults(func=_reproduce)

    bench = sub.add_parser("bench", help="benchmarks against the anchors (prints, and writes JSON with --json)")
    bench.add_argument("suite", choices=["all", "physics", "scan", "features", "explore", "relieff", "learn", "kernels",
                                         "view"],
                       help="one suite, or all of them into one JSON")
    bench.add_argument("--readme", metavar="PATH",
                       help="the README of a source checkout: regenerate the suite's table wherever in its "
                            "documentation it lives (afford docs regenerates every table)")
    bench.add_argument("--json", metavar="PATH")
    bench.add_argument("--references-json", metavar="PATH",
                       help="learn: also write each size's accuracies beside the references' here")
    bench.add_argument("--store", default="data/complex-10k.zarr",
                       help="learn: a complex store of at least 10,000 trials (explored there, seed 2026, if missing)")
    bench.add_argument("--sizes", default="2000,4000,8000", help="learn: training sizes (the unscaled "
                       "computation runs beside those up to 4,000)")
    bench.add_argument("--progress", action="store_true", help="learn: the stages' progress bars")
    bench.add_argument("--repeats", type=int, default=3, help="timed repetitions per figure (best is kept)")
    bench.add_argument("--anchors", metavar="DIR", help="folder with the anchor programs (default: ../shared/anchors)")
    bench.add_argument("--trials", type=int, default=64, help="explore: trials timed")
    bench.add_argument("--workers", type=int, help="explore: worker processes (default: every core)")
    bench.add_argument("--agreement", type=int, default=0, metavar="N",
                       help="explore: also check the shortcuts' outcomes against the full simulation over N trials")
    bench.set_defaults(func=_bench)

    doc = sub.add_parser("docs", help="regenerate the generated tables of the README and the documentation site, "
                                      "and its pictures, from the committed results they come from")
    doc.add_argument("--readme", default="README.md", help="the README of a source checkout (default %(default)s)")
    doc.add_argument("--check", action="store_true", help="only check: exit 1 if a block differs from its results")
    doc.set_defaults(func=_docs)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``afford`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(argv) if argv is not None else sys.argv[1:]  # as typed: the models record it
    if getattr(args, "repeats", 1) is not None and getattr(args, "repeats", 1) < 1:
        parser.error("--repeats must be at least 1")
    # One line for the user, never a traceback: exit 2 for input afford or the file system refused
    # (the message names the file or value), 1 for a simulation that failed, 130 for Ctrl-C.
    import signal

    from afford._core import SimulationError

    def terminated(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt  # SIGTERM (kill, a scheduler's stop) ends a command as Ctrl-C does

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, terminated)
    try:
        _check_text(args)
        _check_counts(args)
        _check_outputs(args)
        code: int = args.func(args)
    except KeyboardInterrupt:
        # A run that writes a store resumes from its commits; the others start again.
        again = "rerun the same command to resume" if args.command == "explore" else "nothing was kept"
        print(f"afford {args.command}: interrupted; {again}", file=sys.stderr)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
