"""The commands of the pipeline's stages: explore, verify, learn, navigate, evaluate."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from afford.cli.checks import seed_list, write_json


def cmd_explore(args: argparse.Namespace) -> int:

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
        write_json(args.json, summary.to_json())
    return 0


def cmd_verify(args: argparse.Namespace) -> int:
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
    write_json(args.json, {"store": args.store, "sound": found.sound, "problems": found.problems,
                            "committed_chunks": found.committed, "chunks": found.chunks, "digests": found.digests,
                            "torn_commit": found.torn})
    return 0 if found.sound else 1


def cmd_learn(args: argparse.Namespace) -> int:
    from afford.exploration import Repository
    from afford.learning.runner import learn_repository
    from afford.report.learning import write_report

    repo = Repository.open(args.store)
    held = [p for p in (Path(args.out) / "model.json", Path(args.out) / "model" / "model.json") if p.exists()]
    if held and not args.overwrite:
        raise ValueError(f"{args.out} holds a model already ({held[0]}): pass --overwrite to replace it, or choose "
                         "another --out")
    behaviours = [b.strip() for b in args.behaviours.split(",")] if args.behaviours else None
    network_seeds = _network_seeds(args)  # refused now, not after the SVMs' minutes
    try:
        model, results = learn_repository(repo, behaviours, n_train=args.train, n_test=args.test,
                                          mirror=not args.no_mirror, clean=not args.no_clean,
                                          stream=True if args.stream else None,
                                          progress=not args.quiet and (args.progress or sys.stderr.isatty()),
                                          **_learn_options(args))
    except KeyError as e:
        raise ValueError(str(e).strip("'\"")) from e
    model.info["command"] = results["command"] = " ".join(["afford", *args.argv])
    networks = Path(args.out) / "model" / "networks"  # where write_report's model keeps its networks
    stale = _forget_networks(networks)
    report = write_report(model, results, args.out)
    _print_learned(results, report)
    if stale:
        print(f"removed the replaced model's {stale} network(s) from {networks}")
    if network_seeds:
        results["networks"] = _learn_networks(args, network_seeds, report)
    if args.json:
        write_json(args.json, results)
    return 0


def _network_seeds(args: argparse.Namespace) -> list[int]:
    """afford learn --networks' seeds (none without it), with PyTorch there to train them."""
    if args.networks is None:
        return []
    seeds = seed_list(args.networks, "--networks")
    if len(set(seeds)) != len(seeds) or len(seeds) > 64:
        raise ValueError(f"--networks must name at most 64 distinct seeds, got {args.networks!r}")
    if not 1 <= args.network_epochs <= 10_000:
        raise ValueError(f"--network-epochs must be 1 .. 10,000, got {args.network_epochs}")
    from afford.learning.network import require_torch

    try:
        require_torch()
    except ImportError as e:
        raise ValueError(f"--networks: {e}") from None
    return seeds


def _forget_networks(folder: Path) -> int:
    """Removes the grid networks of a model being replaced (its networks/, and their results): they
    were learned on its trials, and navigate would perceive through them. How many there were."""
    files = [*folder.glob("network-*.npz"), *(folder / "clean").glob("network-*.npz")]
    for f in [*files, folder / "results.json"]:
        f.unlink(missing_ok=True)
    return len(files)


def _learn_networks(args: argparse.Namespace, seeds: list[int], report: Path) -> dict[str, Any]:
    """afford learn --networks: the networks learned on the model's split into its networks/, their
    figures beside the SVMs' written there (results.json) and added to the report in ``report``
    (the folder write_report wrote)."""
    from afford.bench.network import markdown
    from afford.learning.network import NetworkConfig
    from afford.learning.network_runner import format_result, learn_networks

    model = Path(args.out) / "model"
    r = learn_networks(args.store, model, seeds=seeds, config=NetworkConfig(epochs=args.network_epochs),
                       progress=not args.quiet and (args.progress or sys.stderr.isatty()), out=model / "networks")
    (model / "networks" / "results.json").write_text(json.dumps(r, indent=1))
    print(format_result(r))
    print(f"networks written to {model / 'networks'}: navigate and evaluate perceive success through them")
    page = report / "report.md"
    if page.is_file():
        page.write_text(page.read_text(encoding="utf-8") + "\n## Grid networks on the same trials\n\n"
                        + markdown([r], ["model/networks/results.json"]) + "\n", encoding="utf-8")
    return r


def _learn_options(args: argparse.Namespace) -> dict[str, Any]:
    """afford learn's search settings and checks (learn_repository's options), each checked before
    the store is read."""
    from afford.learning.search import DEFAULT_CS, DEFAULT_KERNEL, DEFAULT_PENALTIES, RBFGrid
    from afford.learning.svm import KERNELS, check_svm_grid

    compare: bool | list[str] = False if args.no_compare or args.compare == "none" else (
        True if args.compare == "all" else [b.strip() for b in args.compare.split(",")])
    if args.samples is not None and args.samples < 1:
        raise ValueError(f"--samples must be at least 1, got {args.samples}")
    try:
        Cs = tuple(float(v) for v in args.C.split(",")) if args.C else DEFAULT_CS
    except ValueError as e:
        raise ValueError(f"--C must be comma-separated numbers, got {args.C!r}") from e
    penalties = tuple(p.strip() for p in args.penalties.split(",")) if args.penalties else DEFAULT_PENALTIES
    check_svm_grid(Cs, penalties)
    kernel = args.kernel if args.kernel is not None else DEFAULT_KERNEL
    if kernel not in KERNELS:
        raise ValueError(f"--kernel must be one of {', '.join(KERNELS)}, got {kernel!r}")
    grid = RBFGrid()
    try:
        grid = RBFGrid(Cs=tuple(float(v) for v in args.kernel_C.split(",")) if args.kernel_C else grid.Cs,
                       gammas=tuple(float(v) for v in args.gammas.split(",")) if args.gammas else grid.gammas)
    except ValueError as e:
        what = "are not comma-separated numbers" if "could not convert" in str(e) else f"are refused: {e}"
        raise ValueError(f"--kernel-C {args.kernel_C or '(default)'} / --gammas {args.gammas or '(default)'} {what}"
                         ) from None
    if (args.kernel_C or args.gammas) and kernel != "rbf":
        raise ValueError("--kernel-C and --gammas set the RBF kernel's search: pass --kernel rbf with them")
    try:
        curve = tuple(float(v) for v in args.curve.split(",")) if args.curve and args.curve != "none" else ()
    except ValueError:
        raise ValueError(f"--curve must be comma-separated fractions in (0, 1) or none, got {args.curve!r}") from None
    if any(not 0 < f < 1 for f in curve):
        raise ValueError(f"--curve must be fractions in (0, 1) of the training trials, got {args.curve!r}")
    if args.noise_trials < 0:
        raise ValueError(f"--noise-trials must be >= 0, got {args.noise_trials}")
    return {"n_jobs": args.jobs, "seed": args.seed, "compare": compare, "n_samples": args.samples, "Cs": Cs,
            "penalties": penalties, "curve": curve, "noise_trials": args.noise_trials, "kernel": kernel, "rbf": grid}


def _print_learned(results: dict[str, Any], out: Path) -> None:
    """afford learn's summary: each behaviour's held-out accuracy and choices, the stages, and
    where the model went."""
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


def _networks_option(args: argparse.Namespace) -> str | None:
    """What --networks / --no-networks ask of navigate and evaluate: a folder, "model" (the
    model's own networks where it has some) or None (its SVMs)."""
    if args.networks and args.no_networks:
        raise ValueError("give --networks or --no-networks, not both")
    return None if args.no_networks else str(args.networks or "model")


def cmd_navigate(args: argparse.Namespace) -> int:
    from afford.execution.runner import navigate
    from afford.report.navigation import format_results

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
                                   networks=_networks_option(args),
                                   online=not args.no_online, any_robot=args.any_robot,
                                   min_probability=min_probability, rule=args.rule,
                                   back_off_m=BACK_OFF_M if args.back_off is None else args.back_off)
    if args.seeds:
        from afford.execution.runner import navigate_seeds
        from afford.report.navigation import seeds_table

        try:
            seeds = [int(v) for v in args.seeds.split(",")]
        except ValueError:
            raise ValueError(f"--seeds must be comma-separated integers, got {args.seeds!r}") from None
        many = navigate_seeds(args.model, args.world, args.steps, args.out, seeds, **options)
        print(seeds_table(many))
        print(f"each seed's pictures and results written to {args.out}/seed-N, the summary to {args.out}/results.json")
        write_json(args.json, many)
        return 0
    results = navigate(args.model, args.world, args.steps, args.out, baseline=args.baseline, seed=args.seed,
                       **options)
    mismatch: Any = results.get("robot_mismatch")
    if mismatch:
        print(f"note: the model was learned with another robot or scanner ({', '.join(mismatch)} differ); "
              "--any-robot let it drive this one")
    print(format_results(results))
    print(f"trajectory picture, video and results written to {args.out}")
    write_json(args.json, results)
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from afford.execution import evaluation
    from afford.report.evaluation import evaluation_table

    if args.seeds and args.random:
        raise ValueError("give --seeds or --random, not both")
    if args.random is not None:
        if not 1 <= args.random <= 1000:
            raise ValueError(f"--random must be 1 .. 1000 rooms, got {args.random}")
        seeds, label = evaluation.random_seeds(args.random), "drawn at run time"
    elif args.seeds:
        seeds, label = seed_list(args.seeds, "--seeds"), "named"
    else:
        if not 1 <= args.rooms <= len(evaluation.EVALUATION_SEEDS):
            raise ValueError(f"--rooms must be 1 .. {len(evaluation.EVALUATION_SEEDS)} (the committed rooms; "
                             f"--seeds or --random for others), got {args.rooms}")
        seeds, label = list(evaluation.EVALUATION_SEEDS[:args.rooms]), "committed"
    if args.online and args.no_online:
        raise ValueError("give --online or --no-online, not both")
    networks = _networks_option(args)
    policies = [p.strip() for p in args.policies.split(",")]
    preferences = {k: v for k, v in (("reach", args.reach), ("failure_cost", args.failure_cost),
                                     ("min_success", args.min_success), ("turn_cost", args.turn_cost))
                   if v is not None}
    reuse = None
    if args.reuse:
        try:
            reuse = json.loads(Path(args.reuse).read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"--reuse {args.reuse} is not UTF-8 JSON: {e}") from None
        if not args.seeds and args.random is None and isinstance(reuse, dict):
            # The rooms of the evaluation reused, under its label (committed, or drawn at run time then).
            seeds = seed_list(",".join(map(str, reuse.get("seeds") or [])), "--reuse's seeds")
            label = str(reuse.get("label", label))
    results = evaluation.evaluate(args.model, seeds, args.steps, args.out, policies=policies, workers=args.workers,
                                  progress=not args.quiet, pictures=not args.no_pictures,
                                  preferences=preferences or None, online=args.online, label=label,
                                  reuse=reuse, turn_side=args.turn_side, networks=networks,
                                  retrace=args.retrace)
    print(evaluation_table(results))
    print(f"per-room results and pictures written to {args.out}")
    write_json(args.json, results)
    return 0
