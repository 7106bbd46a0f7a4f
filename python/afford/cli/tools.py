"""The commands that look at one thing: the behaviours, a scan, a 3-D view, a perception, the docs."""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

from afford.cli.checks import write_json


def cmd_demo(args: argparse.Namespace) -> int:
    from afford.demo import rows_as_json, run_demo

    text, rows = run_demo(args.world, args.picture)
    print(text)
    payload: dict[str, Any] = {"world": args.world, "behaviours": rows_as_json(rows)}
    if not args.only_behaviours:
        from afford.report.reproduction import summary
        from afford.reproduce import Sizes, run

        print("\nNow the whole of chapter 6 at a small size: explore, learn, generalise, navigate, apertures ...",
              flush=True)
        results = run(args.out, Sizes.quick(), progress=False)
        print("\n" + summary(results, args.out))
        payload["reproduction"] = {"out": args.out, "seconds": results["seconds"]}
    write_json(args.json, payload)
    return 0


def cmd_behaviours(args: argparse.Namespace) -> int:
    from afford.demo import behaviour_rows, format_table, rows_as_json
    from afford.worlds import load_world

    rows = behaviour_rows(load_world("empty_arena"))
    print("Free-space displacement of each behaviour next to Table 5.1 (the empty arena; d2 left-positive):")
    print(format_table(rows))
    write_json(args.json, {"behaviours": rows_as_json(rows)})
    return 0


def cmd_scan(args: argparse.Namespace) -> int:
    from afford._core import ScannerConfig
    from afford.perception.range_images import save_range_image
    from afford.worlds import load_world

    world = load_world(args.world)
    config = ScannerConfig()
    config.seed = args.seed
    image = world.robot.scan(config)
    out = save_range_image(image, args.png, colour=args.colour)
    print(f"scanned {args.world}: {image.rows} x {image.cols} beams, written to {out}")
    if args.footprint:
        from afford._core import table_5_1
        from afford.perception.range_images import footprint_grids, save_grid_overlay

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


def cmd_view(args: argparse.Namespace) -> int:
    from afford.pictures import viewer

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


def cmd_perceive(args: argparse.Namespace) -> int:
    from afford.learning import AffordanceModel
    from afford.perception.scan_files import read_scan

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
    write_json(args.json, {"scan": args.scan, "model": args.model, "afforded": afforded})
    return 0


def cmd_docs(args: argparse.Namespace) -> int:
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
