"""The ``afford`` command line's parser: every subcommand, its options and their help."""

from __future__ import annotations

import argparse
from typing import Any, NoReturn

from afford.cli.pipeline import cmd_evaluate, cmd_explore, cmd_learn, cmd_navigate, cmd_verify
from afford.cli.studies import cmd_bench, cmd_experiment, cmd_reproduce
from afford.cli.tools import cmd_behaviours, cmd_demo, cmd_docs, cmd_perceive, cmd_scan, cmd_view


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose refusals are one line (the usage is what --help is for)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand (each a _Parser: add_subparsers takes its class)."""
    from afford import __version__

    parser = _Parser(prog="afford", description="The ``afford`` command line.")
    parser.add_argument("--version", action="version", version=f"afford {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_demo(sub)
    _add_behaviours(sub)
    _add_scan(sub)
    _add_explore(sub)
    _add_verify(sub)
    _add_learn(sub)
    _add_navigate(sub)
    _add_evaluate(sub)
    _add_experiment(sub)
    _add_view(sub)
    _add_perceive(sub)
    _add_reproduce(sub)
    _add_bench(sub)
    _add_docs(sub)
    return parser


def _add_outputs(parser: Any, what: str, bars: str = "no progress bar") -> None:
    """The two options every long-running subcommand shares: ``--quiet`` (no progress bars) and
    ``--json`` (its ``what`` also written as JSON)."""
    parser.add_argument("--quiet", action="store_true", help=bars)
    parser.add_argument("--json", metavar="PATH", help=f"also write the {what} as JSON")


def _add_demo(sub: Any) -> None:
    """The options of ``afford demo``."""
    demo = sub.add_parser("demo", help="the seven behaviours in a world, then chapter 6 at a small size, summarised")
    demo.add_argument("--world", default="complex_arena", help="a shipped world's name or an XML file")
    demo.add_argument("--json", metavar="PATH", help="also write the table as JSON")
    demo.add_argument("--picture", metavar="PNG", help="also draw the paths top-down (free space beside the world)")
    demo.add_argument("--out", default="afford-demo", metavar="DIR", help="where the small reproduction goes")
    demo.add_argument("--only-behaviours", action="store_true",
                      help="only the seven behaviours (seconds), not the small reproduction (about two minutes)")
    demo.set_defaults(func=cmd_demo)


def _add_behaviours(sub: Any) -> None:
    """The options of ``afford behaviours``."""
    beh = sub.add_parser("behaviours", help="free-space displacement of each behaviour next to Table 5.1")
    beh.add_argument("--json", metavar="PATH")
    beh.set_defaults(func=cmd_behaviours)


def _add_scan(sub: Any) -> None:
    """The options of ``afford scan``."""
    scan = sub.add_parser("scan", help="a 720 x 720 laser scan of a world, written as a PNG range image")
    scan.add_argument("--world", default="complex_arena", help="a shipped world's name or an XML file")
    scan.add_argument("--png", required=True, metavar="PATH")
    scan.add_argument("--colour", action="store_true", help="a colour map instead of grey levels")
    scan.add_argument("--seed", type=int, default=0, help="seed of the range noise")
    scan.add_argument("--footprint", metavar="BEHAVIOUR",
                      help="also draw the grids that see the ground this behaviour's footprint sweeps")
    scan.add_argument("--footprint-png", metavar="PATH", help="where the overlay goes (default: beside --png)")
    scan.set_defaults(func=cmd_scan)


def _add_explore(sub: Any) -> None:
    """The options of ``afford explore``."""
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
    _add_outputs(explore, "summary")
    explore.set_defaults(func=cmd_explore)


def _add_verify(sub: Any) -> None:
    """The options of ``afford verify``."""
    verify = sub.add_parser("verify", help="check every committed chunk of an exploration store against its digests")
    verify.add_argument("store", help="an exploration store (afford explore --out)")
    _add_outputs(verify, "findings")
    verify.set_defaults(func=cmd_verify)


def _add_learn(sub: Any) -> None:
    """The options of ``afford learn``."""
    learn = sub.add_parser("learn", help="ReliefF, tau and an RBF-kernel or linear SVM per behaviour from a store")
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
                       help="ReliefF samples M trials (Algorithm 2's m; default all, each once, or with the "
                            "training trials streamed 2,000, afford.learning.stored.STREAM_SAMPLES)")
    learn.add_argument("--stream", action="store_true",
                       help="leave the training trials' features in the store and read them chunk by chunk (ReliefF "
                            "streamed over them, the fits reading their columns); by default when they would take "
                            "over 4 GB (afford.learning.runner.STREAM_ABOVE_BYTES)")
    learn.add_argument("--networks", metavar="SEEDS",
                       help="also learn grid networks on the same training trials, one per seed (e.g. 0,1), into "
                            "the model's networks/ (what navigate and evaluate then perceive success through), "
                            "scored beside the SVMs on the test trials; needs PyTorch (pip install "
                            "'afford[network]')")
    learn.add_argument("--network-epochs", type=int, default=30, metavar="N",
                       help="with --networks: passes over the training trials and their mirror images")
    learn.add_argument("--progress", action="store_true",
                       help="show the stages' progress bars with the time left (default: when on a terminal)")
    _add_outputs(learn, "results", bars="no progress bars")
    learn.set_defaults(func=cmd_learn)


def _add_navigate(sub: Any) -> None:
    """The options of ``afford navigate``."""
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
    nav.add_argument("--networks", metavar="DIR", help="the learned policy perceives success through these grid "
                     "networks (afford bench network --out), and staying clean through their clean/ networks or "
                     "else the model's clean models (default: the model's own networks/ when it has some, as "
                     "complex has)")
    nav.add_argument("--no-networks", action="store_true", help="the learned policy perceives through the model's "
                     "SVMs even where the model has networks")
    _add_outputs(nav, "results")
    nav.set_defaults(func=cmd_navigate)


def _add_evaluate(sub: Any) -> None:
    """The options of ``afford evaluate``."""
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
    ev.add_argument("--turn-cost", type=float, metavar="M", help="metres a random turn costs the rule beyond its "
                    "change of heading")
    ev.add_argument("--online", action="store_true", help="the learned policy learns from its mistakes (off by "
                    "default: afford.execution.evaluation.ONLINE)")
    ev.add_argument("--no-online", action="store_true", help="the learned policy does not learn from its mistakes "
                    "(the default; kept for scripts)")
    ev.add_argument("--networks", metavar="DIR", help="the learned policy perceives success through these grid "
                    "networks (afford bench network --out), and staying clean through their clean/ networks or "
                    "else the model's clean models (default: the model's own networks/ when it has some, as "
                    "complex has)")
    ev.add_argument("--no-networks", action="store_true", help="the learned policy perceives through the model's "
                    "SVMs even where the model has networks")
    ev.add_argument("--turn-side", choices=("random", "perceived", "physics"), default="random",
                    help="how a random turn chooses its side: at random (default, the thesis's), towards what "
                         "the policy perceived as most open, or, as a ceiling, as the physics judges it (the "
                         "drawn side, the other, or backing off first: what perceiving its own turns would give "
                         "the learned policy and the oracle; never the baseline's)")
    ev.add_argument("--retrace", action="store_true",
                    help="where nothing is worth doing right after a clean behaviour, drive that behaviour back "
                         "the way it came instead of turning at random as the thesis's navigator does (every "
                         "policy alike; off by default: afford.execution.evaluation.RETRACE)")
    ev.add_argument("--reuse", metavar="RESULTS",
                    help="take the runs of the baseline and the oracle (which do not read the model) not named in "
                         "--policies from an earlier results.json of the same steps and preferences; without --seeds "
                         "or --random, its rooms")
    ev.add_argument("--no-pictures", action="store_true", help="skip the per-room pictures")
    _add_outputs(ev, "results")
    ev.set_defaults(func=cmd_evaluate)


def _add_experiment(sub: Any) -> None:
    """The options of ``afford experiment``."""
    exp = sub.add_parser("experiment", help="chapter 6's experiments: predicted beside simulated outcomes")
    exp.add_argument("name", choices=["systematic", "apertures", "generalisation", "body-scaling", "criterion"],
                     help="systematic: the sweeps of 6.4 (Figures 6.7-6.12); apertures: gap widths (Figure 6.17); "
                          "generalisation: Table 6.4's 16 training cases; body-scaling: robots of other widths "
                          "learn from scratch and face the gaps; criterion: a store relabelled at other fractions "
                          "of the free-space displacement, each labelling learned")
    exp.add_argument("source", nargs="?", help="systematic, apertures: a model folder or a shipped model (complex); "
                                               "generalisation: a simple-environment store (afford explore --env "
                                               "simple); criterion: a complex store; body-scaling: none")
    exp.add_argument("--out", required=True, metavar="DIR", help="where the pictures and results go")
    exp.add_argument("--size", type=int, default=9, help="systematic: configurations per side of each grid")
    exp.add_argument("--jobs", type=int, default=1,
                     help="generalisation, criterion: threads of the ReliefF kernel and processes of the SVM fits "
                          "(-1: every core)")
    exp.add_argument("--seed", type=int, default=0, help="generalisation, body-scaling: seed of the splits and folds")
    exp.add_argument("--scales", default="0.7,1,1.4", help="body-scaling: width scales of Kurt3D, comma-separated")
    exp.add_argument("--trials", type=int, default=1000, help="body-scaling: complex trials each robot explores")
    exp.add_argument("--workers", type=int,
                     help="body-scaling: exploration worker processes; criterion: the processes that simulate again "
                          "what a shortcut cut short (default: every core)")
    exp.add_argument("--fractions", default="0.5,0.6,0.7,0.8,0.9", metavar="LIST",
                     help="criterion: the fractions of the free-space displacement relabelled at (the thesis: 0.8)")
    exp.add_argument("--train", type=int, default=2000, help="criterion: training trials (default 2000)")
    exp.add_argument("--test", type=int, default=1000, help="criterion: held-out trials (default 1000)")
    exp.add_argument("--kernel", choices=["linear", "rbf"],
                     help="criterion: the SVM's kernel (default: afford learn's; with rbf the linear SVMs are "
                          "tested beside it)")
    exp.add_argument("--no-mirror", action="store_true", help="criterion: learn from the trials alone")
    exp.add_argument("--any-robot", action="store_true",
                     help="systematic, apertures: use a model learned with another robot or scanner than Kurt3D's")
    _add_outputs(exp, "results")
    exp.set_defaults(func=cmd_experiment)


def _add_view(sub: Any) -> None:
    """The options of ``afford view``."""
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
    view.set_defaults(func=cmd_view)


def _add_perceive(sub: Any) -> None:
    """The options of ``afford perceive``."""
    per = sub.add_parser("perceive", help="which behaviours a range image from a file affords (real scans)")
    per.add_argument("model", help="a model folder or a shipped model: complex")
    per.add_argument("scan", help="a .npy of metres, a 16-bit .png of millimetres or an organised .pcd (720 x 720, "
                                  "Kurt3D's geometry: see afford.perception.scan_files)")
    per.add_argument("--any-robot", action="store_true", help="judge with a model learned for another scanner")
    per.add_argument("--json", metavar="PATH", help="also write the answers as JSON")
    per.set_defaults(func=cmd_perceive)


def _add_reproduce(sub: Any) -> None:
    """The options of ``afford reproduce``."""
    rep = sub.add_parser("reproduce", help="chapter 6 end to end: every table and figure beside the thesis's")
    rep.add_argument("--out", default="reproduction", metavar="DIR", help="where every stage and the report go")
    rep.add_argument("--quick", action="store_true", help="the same pipeline at small sizes (a few minutes)")
    rep.add_argument("--workers", type=int, help="exploration worker processes (default: every core)")
    rep.add_argument("--jobs", type=int, default=-1, help="ReliefF threads (-1: every core)")
    rep.add_argument("--seed", type=int, default=0)
    _add_outputs(rep, "stage times", bars="no progress bars")
    rep.set_defaults(func=cmd_reproduce)


def _add_bench(sub: Any) -> None:
    """The options of ``afford bench``."""
    bench = sub.add_parser("bench", help="benchmarks against the anchors (prints, and writes JSON with --json)")
    bench.add_argument("suite", choices=["all", "physics", "scan", "features", "explore", "relieff", "relieff-sampling",
                                         "learn", "curve", "kernels", "nystroem", "network", "view"],
                       help="one suite, or all of them into one JSON")
    bench.add_argument("--readme", metavar="PATH",
                       help="the README of a source checkout: regenerate the suite's table wherever in its "
                            "documentation it lives (afford docs regenerates every table)")
    bench.add_argument("--json", metavar="PATH")
    bench.add_argument("--references-json", metavar="PATH",
                       help="learn: also write each size's accuracies beside the references' here")
    bench.add_argument("--store", help="learn: a complex store of at least 10,000 trials (default "
                       "data/complex-10k.zarr, explored there, seed 2026, if missing); relieff-sampling: a store of at "
                       "least 10,000 trials (default data/complex-10k-s7010.zarr); nystroem: a store of at least "
                       "10,000 trials (default data/complex-50k-s7050.zarr)")
    bench.add_argument("--model", metavar="DIR", help="network: the learned SVM model whose training and test trials "
                       "the networks learn and are tested on (its store: --store), or --curve")
    bench.add_argument("--curve", metavar="RESULTS", help="network: instead of --model, the split and the kernel "
                       "SVM's figures of one size (--train) of this learning curve's results (afford bench curve)")
    bench.add_argument("--train", type=int, metavar="N", help="network: with --curve, the size's training trials")
    bench.add_argument("--seeds", default="0,1,2,3", help="network: one network per seed (default 0,1,2,3)")
    bench.add_argument("--epochs", type=int, default=30, help="network: passes over the training trials")
    bench.add_argument("--out", metavar="DIR", help="network: save each seed's network here (network-SEED.npz)")
    bench.add_argument("--outcome", choices=["success", "clean"], default="success",
                       help="network: what the networks learn: success, or clean (touching nothing that stays put; "
                            "compared with --model's clean models) (default success)")
    bench.add_argument("--sizes", help="learn: training sizes (default 2000,4000,8000; the unscaled "
                       "computation runs beside those up to 4,000); curve: default 1000,2000,...,48000")
    bench.add_argument("--checkpoint", metavar="PATH", help="curve: write each size here as it finishes, and go on "
                       "from the sizes a checkpoint of the same store and split holds")
    bench.add_argument("--progress", action="store_true", help="learn: the stages' progress bars")
    bench.add_argument("--repeats", type=int, default=3,
                       help="timed repetitions per figure (best is kept; explore: runs of its trials)")
    bench.add_argument("--anchors", metavar="DIR", help="folder with the anchor programs (default: ../shared/anchors)")
    bench.add_argument("--trials", type=int,
                       help="explore: trials timed (default: afford.bench.explore.TRIALS, enough to time the "
                            "trials' sustained rate rather than the workers' start)")
    bench.add_argument("--workers", type=int, help="explore: worker processes (default: every core)")
    bench.add_argument("--agreement", type=int, default=0, metavar="N",
                       help="explore: also check the shortcuts' outcomes against the full simulation over N trials")
    bench.set_defaults(func=cmd_bench)


def _add_docs(sub: Any) -> None:
    """The options of ``afford docs``."""
    doc = sub.add_parser("docs", help="regenerate the generated tables of the README and the documentation site, "
                                      "and its pictures, from the committed results they come from")
    doc.add_argument("--readme", default="README.md", help="the README of a source checkout (default %(default)s)")
    doc.add_argument("--check", action="store_true", help="only check: exit 1 if a block differs from its results")
    doc.set_defaults(func=cmd_docs)

