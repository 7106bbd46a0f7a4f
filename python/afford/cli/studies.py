"""The commands that run studies: the experiments, the reproduction of chapter 6, the benchmarks."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from afford.cli.checks import BODY_SCALES, MAX_BODY_TRIALS, MAX_SYSTEMATIC_SIZE, write_json


def cmd_experiment(args: argparse.Namespace) -> int:
    from afford.experiments import runner
    from afford.report import experiments as report

    if args.name != "body-scaling" and args.source is None:
        needed = {"generalisation": "a simple-environment store", "criterion": "an exploration store"}
        raise ValueError(f"experiment {args.name} needs a source: {needed.get(args.name, 'a model')}")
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
    fractions = _fractions(args)
    if args.name == "criterion":
        result = _criterion(args, fractions)
        print(report.format_criterion(result))
    elif args.name == "body-scaling":
        result = runner.body_scaling(args.out, scales, trials=args.trials, workers=args.workers, jobs=args.jobs,
                                     seed=args.seed, progress=not args.quiet)
        print(report.format_body_scaling(result))
    elif args.name == "systematic":
        result = runner.systematic(args.source, args.out, size=args.size, progress=not args.quiet,
                                   any_robot=args.any_robot)
        print(report.format_systematic(result))
    elif args.name == "apertures":
        result = runner.apertures(args.source, args.out, progress=not args.quiet, any_robot=args.any_robot)
        print(report.format_apertures(result))
    else:
        result = runner.generalisation(args.source, args.out, jobs=args.jobs, seed=args.seed, progress=not args.quiet)
        print(report.format_generalisation(result))
    print(f"pictures and results written to {args.out}")
    write_json(args.json, result)
    return 0


def _fractions(args: argparse.Namespace) -> list[float]:
    """``experiment criterion``'s ``--fractions``, checked whichever experiment runs."""
    from afford.experiments.criterion import check_fractions

    try:
        values = [float(v) for v in args.fractions.split(",")]
    except ValueError:
        raise ValueError(f"--fractions must be comma-separated numbers, got {args.fractions!r}") from None
    if args.train < 2 or args.test < 1:
        raise ValueError(f"--train must be at least 2 and --test at least 1, got {args.train} and {args.test}")
    return check_fractions(values, "--fractions")


def _criterion(args: argparse.Namespace, fractions: list[float]) -> dict[str, Any]:
    """``afford experiment criterion``, its options checked."""
    from afford.experiments import runner

    settings = {} if args.kernel is None else {"kernel": args.kernel}
    return runner.criterion(args.source, args.out, fractions, n_train=args.train, n_test=args.test, seed=args.seed,
                            mirror=not args.no_mirror, workers=args.workers, n_jobs=args.jobs,
                            progress=not args.quiet, **settings)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from afford.reproduce import Sizes, run

    results = run(args.out, Sizes.quick() if args.quick else Sizes.full(), workers=args.workers, jobs=args.jobs,
                  seed=args.seed, progress=not args.quiet)
    print(f"chapter 6 reproduced in {results['seconds']['total'] / 60:.1f} min: {args.out}/report.md and "
          f"{args.out}/report.html")
    write_json(args.json, {key: results[key] for key in ("seconds", "cpu_stolen", "sizes")})
    return 0


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"--seeds must be comma-separated integers, got {text!r}") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds must name distinct seeds, got {text!r}")
    return seeds


def _suite(suite: str, args: argparse.Namespace, sizes: list[int] | None) -> dict[str, Any]:
    """One bench suite run, its figures printed."""
    from afford.bench import (
        curve,
        explore,
        features,
        kernels,
        learn,
        nystroem,
        physics,
        relieff,
        relieff_sampling,
        scan,
        view,
    )

    if suite == "network":
        from afford.learning.network import NetworkConfig
        from afford.learning.network_runner import format_result, learn_networks

        if args.store is None or (args.model is None) == (args.curve is None) or (args.curve and not args.train):
            raise ValueError("afford bench network needs --store and either --model (a learned SVM model of that "
                             "store) or --curve RESULTS with --train N (a learning curve's size)")
        result = learn_networks(args.store, args.model, seeds=_seeds(args.seeds),
                                config=NetworkConfig(epochs=args.epochs), progress=True, out=args.out,
                                curve=(args.curve, args.train) if args.curve is not None else None,
                                outcome=args.outcome)
        print(format_result(result))
    elif suite == "curve":
        result = curve.run(store=args.store or curve.DEFAULT_STORE, sizes=sizes or curve.SIZES,
                           checkpoint=args.checkpoint, progress=args.progress)
        print(curve.format_result(result))
    elif suite == "kernels":
        result = kernels.run(progress=args.progress)
        print(kernels.format_result(result))
    elif suite == "learn":
        sizes = sizes or [2000, 4000, 8000]
        result = learn.run(store=args.store or learn.DEFAULT_STORE, sizes=sizes,
                           unscaled=[n for n in sizes if n <= 4000], progress=args.progress)
        print(learn.format_result(result))
    elif suite == "relieff-sampling":
        result = relieff_sampling.run(store=args.store or relieff_sampling.DEFAULT_STORE)
        print(relieff_sampling.format_result(result))
    elif suite == "nystroem":
        result = nystroem.run(store=args.store or nystroem.DEFAULT_STORE)
        print(nystroem.format_result(result))
    elif suite == "relieff":
        result = relieff.run()
        print(relieff.format_result(result))
    elif suite == "explore":
        result = explore.run(trials=args.trials or explore.TRIALS, workers=args.workers, agreement=args.agreement,
                             progress=True, repeats=args.repeats)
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


def cmd_bench(args: argparse.Namespace) -> int:
    # Every argument checked before any suite runs (a suite takes minutes).
    if args.readme is not None and not Path(args.readme).is_file():
        raise ValueError(f"--readme {args.readme}: no such file (expected the README.md of a source checkout)")
    if args.anchors is not None and not Path(args.anchors).is_dir():
        raise ValueError(f"--anchors {args.anchors}: no such folder (expected the anchors' programs)")
    try:
        sizes = None if args.sizes is None else [int(v) for v in args.sizes.split(",")]
    except ValueError:
        raise ValueError(f"--sizes must be comma-separated integers, got {args.sizes!r}") from None
    if sizes is not None and any(not 1 <= n <= 1_000_000 for n in sizes):
        raise ValueError(f"--sizes must each be 1 .. 1,000,000 training trials, got {args.sizes!r}")
    if args.checkpoint is not None and args.suite != "curve":
        raise ValueError(f"--checkpoint is the curve suite's (afford bench curve); the {args.suite} suite keeps none")
    if args.trials is not None and not 1 <= args.trials <= 100_000:
        raise ValueError(f"--trials must be 1 .. 100,000, got {args.trials}")
    if not 0 <= args.agreement <= 100_000:
        raise ValueError(f"--agreement must be 0 .. 100,000 trials, got {args.agreement}")
    if not 1 <= args.repeats <= 1000:
        raise ValueError(f"--repeats must be 1 .. 1000, got {args.repeats}")

    from afford.bench import curve, kernels, learn, nystroem, relieff_sampling, table
    from afford.resources import machine

    if args.suite == "all":
        suites = ("physics", "scan", "features", "explore", "relieff")
        payload: dict[str, Any] = {s: _suite(s, args, sizes) for s in suites}
    else:
        payload = _suite(args.suite, args, sizes)
    payload.setdefault("machine", machine())  # committed results name what they were measured on
    write_json(args.json, payload)
    references = learn.references_payload(payload) if args.suite == "learn" else None
    if references is not None:
        write_json(args.references_json, references)
    if args.readme:
        # The tables live on the documentation's pages (afford.docs.home finds each one's page).
        from afford.docs import write_block

        if args.suite == "network":  # every committed run of the outcome (afford.docs.NETWORK_RUNS, CLEAN_NETWORK_RUNS)
            from afford.docs import BLOCKS

            name = "bench-network-clean" if args.outcome == "clean" else "bench-network"
            written = [write_block(args.readme, name, BLOCKS[name](Path(args.readme).parent))]
        elif args.suite in ("kernels", "relieff-sampling", "nystroem", "curve"):
            by_name = {"kernels": kernels, "relieff-sampling": relieff_sampling, "nystroem": nystroem, "curve": curve}
            markdown = by_name[args.suite].markdown
            written = [write_block(args.readme, f"bench-{args.suite}", markdown(payload))]
        elif references is not None:
            written = [write_block(args.readme, "bench-learn", learn.markdown(payload)),
                       write_block(args.readme, "bench-learn-references", learn.references_markdown(references))]
        else:
            written = [write_block(args.readme, "bench",
                                   table.markdown(payload if args.suite == "all" else {args.suite: payload}))]
        print(f"{args.suite}: regenerated the tables in {', '.join(sorted({str(p) for p in written}))}")
    return 0
