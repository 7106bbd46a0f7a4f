"""The report of ``afford learn`` beside the thesis (Figure 6.2, Table 6.2, Figure 6.5): the tables of
test accuracy next to the majority baseline, tau and relevant features, diagnostics and perceptual
economy, the relevant grids and tau curves as pictures, and the report folder that holds them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from afford import thesis
from afford.learning.model import AffordanceModel
from afford.pictures.figures import save_figure, subplots


def save_diagnostics(results: dict[str, Any], path: str | Path) -> Path | None:
    """The reliability diagram of every behaviour and, when measured, the learning curves."""
    rows = {n: r for n, r in results["behaviours"].items() if r.get("diagnostics", {}).get("reliability")}
    if not rows:
        return None
    curves = any(r.get("learning_curve") for r in results["behaviours"].values())
    fig, axes = subplots(1, 2 if curves else 1, figsize=(10 if curves else 5, 4), dpi=120, squeeze=False)
    ax = axes[0][0]
    ax.plot([0, 1], [0, 1], color="0.6", linestyle="--", linewidth=1)
    for name, r in rows.items():
        pts = r["diagnostics"]["reliability"]
        ax.plot([p["mean_probability"] for p in pts], [p["success_rate"] for p in pts], "o-", markersize=3,
                label=name, linewidth=1)
    ax.set_xlabel("predicted probability of success")
    ax.set_ylabel("share that succeeded (held-out)")
    ax.set_title("reliability of the calibrated probabilities", fontsize=9)
    ax.legend(fontsize=6)
    if curves:
        ax = axes[0][1]
        for name, r in results["behaviours"].items():
            c = r.get("learning_curve", [])
            ax.plot([p["train"] for p in c], [p["test_accuracy"] * 100 for p in c], "o-", markersize=3, label=name)
        ax.axhline(thesis.ACCURACY * 100, color="0.5", linestyle=":", label="thesis ~94%")
        ax.set_xlabel("training trials")
        ax.set_ylabel("held-out accuracy (%)")
        ax.set_title("learning curve", fontsize=9)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return save_figure(fig, path)


def diagnostics_table(model: AffordanceModel) -> str:
    """The README's diagnostics table, from the results a model keeps: each behaviour's held-out
    accuracy beside its noise ceiling, borderline share, the share of its errors near the
    threshold, its calibration error and its learning curve."""
    r = model.info.get("results")
    if not r or not any(b.get("borderline") for b in r["behaviours"].values()):
        raise ValueError("the model keeps no diagnostics (learned before they were kept): relearn it")
    sizes: list[dict[str, Any]] = next((b["learning_curve"] for b in r["behaviours"].values()
                                        if b.get("learning_curve")), [])
    # The learning curve's columns, when the learning kept one (afford learn --curve none keeps none).
    lines = ["| behaviour | held-out accuracy | noise ceiling | outcomes within 10% of the threshold | cut short | "
             "errors near the threshold | calibration error |" + "".join(f" {p['train']:,} trials |" for p in sizes),
             "| --- | --- | --- | --- | --- | --- | --- |" + " --- |" * len(sizes)]
    for name, b in r["behaviours"].items():
        ceiling = b.get("noise_ceiling")
        curve = "".join(f" {p['test_accuracy']:.1%} |" for p in (b.get("learning_curve") or [] if sizes else []))
        lines.append(f"| {name} | {b['test_accuracy']:.1%} | {f'{ceiling:.1%}' if ceiling is not None else '-'} | "
                     f"{b['borderline']['within_10pct']:.1%} | {b['borderline']['cut_short']:.1%} | "
                     f"{b['borderline_error_share']:.0%} | {b['calibration_error']:.3f} |{curve}")
    lines += ["", f"Noise ceiling over {r.get('noise_trials', 0)} held-out trials"
              + ("; the last columns are the learning curve (held-out accuracy against training trials)." if sizes
                 else "; the learning kept no curve of its own.")]
    return "\n".join(lines)


def svm_label(r: dict[str, Any]) -> str:
    """A behaviour's SVM as the reports name it, from its results: "L2, C = 0.003" (linear) or
    "RBF, C = 4, γ = 2/n" (gamma per 1/n, n its relevant features), with ", Nystroem (2,000
    components)" where the final fit was that approximation."""
    if r.get("kernel", "linear") == "linear":
        return f"{r['penalty'].upper()}, C = {r['C']:g}"
    label = f"RBF, C = {r['C']:g}, γ = {r['gamma'] * r['n_relevant']:.3g}/n"
    return label + (f", Nystroem ({r['n_support']:,} components)" if r.get("kernel_fit") == "nystroem" else "")


def run_sentence(run: dict[str, Any]) -> str:
    """A learning run's time, peak memory and reads of its store beside its goals, from what
    ``afford learn --json`` wrote (its seconds, peak_rss_mb, stages and store_passes) with the
    machine it ran on and the goals."""
    m, g = run["machine"], run["goals"]
    stages = ", ".join(f"{k.replace('_', ' ')} {v['seconds'] / 60:.1f}" for k, v in run["stages"].items())
    return (f"*On {m['cores']} cores of an {m['cpu']} ({m['date']}): learned in {run['seconds'] / 60:.1f} min (goal "
            f"≤ {g['seconds'] / 60:.0f}) with a peak of {run['peak_rss_mb'] / 1024:.1f} GB (goal ≤ "
            f"{g['peak_rss_mb'] / 1024:.0f}; the process and its workers, their shared pages counted in each), the "
            f"store's features read {run['store_passes']} times; minutes by stage: {stages}.*")


def learning_table(model: AffordanceModel, alone: dict[str, Any] | None = None) -> str:
    """The README's learning table: each behaviour's held-out accuracy beside the majority class,
    its tau, SVM and relevant features beside Table 6.2, from the results a model keeps (those of
    learn_repository), and where the store came from. ``alone``: the results (afford learn
    --json) of learning from the same split without mirror images, shown beside."""
    return info_learning_table(model.info, alone)


def info_learning_table(info: dict[str, Any], alone: dict[str, Any] | None = None) -> str:
    """learning_table from a model's info (AffordanceModel.info) alone: the table of a model that
    is not shipped, from its info kept as a results file."""
    r = info.get("results")
    if not r:
        raise ValueError("the model keeps no learning results (learned before they were kept): relearn it")
    if alone is not None and (alone.get("mirror") or alone["train"] != r["train"] or alone["test"] != r["test"]):
        raise ValueError("the results beside the model must be learned from the same split without mirror images")
    run = info.get("store_run", {})
    mirrored = bool(info.get("mirror"))
    linear = all("linear" in b for b in r["behaviours"].values())
    side = (["linear SVM (the thesis's form)"] if linear else []) + (["from the trials alone"] if alone is not None
                                                                      else [])
    lines = ["| " + " | ".join(["behaviour", "held-out accuracy", *side, "majority baseline", "τ", "SVM",
                                "relevant features (thesis Table 6.2)", "share", "distance / φ / θ"]) + " |",
             "| " + " | ".join(["---"] * (8 + len(side))) + " |"]
    for name, b in r["behaviours"].items():
        k = b["relevant_kinds"]
        beside = ([f"{b['linear']['test_accuracy']:.1%}"] if linear else []) + (
            [f"{alone['behaviours'][name]['test_accuracy']:.1%}"] if alone is not None else [])
        lines.append("| " + " | ".join([
            name, f"{b['test_accuracy']:.1%}", *beside, f"{b['majority_baseline']:.1%}", f"{b['tau']:.3g}",
            svm_label(b),
            f"{b['n_relevant']} ({thesis.TABLE_6_2.get(name, (None, '-'))[1]})", f"{b['share_of_features']:.2%}",
            f"{k['distance']} / {k['phi']} / {k['theta']}"]) + " |")
    accs = [b["test_accuracy"] for b in r["behaviours"].values()]
    linear_mean = np.mean([b["linear"]["test_accuracy"] for b in r["behaviours"].values()]) if linear else None
    made = (f"`afford explore --env {run.get('environment')} --trials {run.get('n_trials')} --seed "
            f"{run.get('run_seed')} --out {info.get('store')}`")
    how = "from the trials and their mirror images" if mirrored else "from the trials alone"
    lines += ["", f"*{r['train']:,} training and {r['test']:,} held-out trials of the {run.get('n_trials', 0):,}-trial "
              f"store {made}, learned {how}; mean held-out accuracy {np.mean(accs):.1%} (thesis: "
              f"~{thesis.ACCURACY:.0%})"
              + (f", the linear SVMs of the same run {linear_mean:.1%}" if linear_mean is not None else "")
              + f"; learned by `{info.get('command', 'afford learn')}`."
              + (f" From the trials alone (`{alone.get('command', 'afford learn --no-mirror')}`): mean "
                 f"{np.mean([b['test_accuracy'] for b in alone['behaviours'].values()]):.1%}." if alone is not None
                 else "") + "*"]
    return "\n".join(lines)


def economy_table(model: AffordanceModel, behaviour: str = "move-forward") -> str:
    """The README's perceptual-economy table of one behaviour, beside the thesis's figures."""
    e = model.perceptual_economy(behaviour)
    L = model.layout
    rows = [("scanner rows", f"{e['scan_rows']} of {L.beam_rows}", e["scan_saved"],
             thesis.ECONOMY["scan_saved"]),
            ("grids computed", f"{e['grids']} of the {e['band_grids']} in that band", e["grids_saved"],
             thesis.ECONOMY["grids_saved"]),
            ("features read", f"{e['features']} of the {e['features_on_grids']} on those grids", e["features_saved"],
             thesis.ECONOMY["features_saved"])]
    return "\n".join(["| level | needed | saved | thesis |", "| --- | --- | --- | --- |"]
                     + [f"| {a} | {b} | {c:.1%} | {d:.1%} |" for a, b, c, d in rows])


def save_relevant_grids(model: AffordanceModel, path: str | Path) -> Path:
    """Figure 6.5: each behaviour's relevant grids (dark) on the 30 x 30 grid of the range image."""
    names = list(model.behaviours)
    fig, axes = subplots(1, len(names), figsize=(2.2 * len(names), 2.6), squeeze=False)
    L = model.layout
    for ax, name in zip(axes[0], names, strict=True):
        img = np.zeros((L.grid_rows, L.grid_cols))
        for g in model.relevant_grids(name):
            img[divmod(g, L.grid_cols)] = 1.0
        ax.imshow(img, cmap="Greys", vmin=0, vmax=1)
        ax.set_title(name, fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("relevant grids per behaviour (dark), range image seen from the robot", fontsize=9)
    return save_figure(fig, path, dpi=110, bbox_inches="tight")


def save_tau_curves(model: AffordanceModel, path: str | Path) -> Path:
    """Figures 6.3 and 6.4: cross-validated accuracy and relevant-feature count against tau."""
    fig, (acc_ax, n_ax) = subplots(1, 2, figsize=(10, 3.6))
    for name, m in model.behaviours.items():
        curve = m.curve()
        taus = [c["tau"] for c in curve]
        line = acc_ax.plot(taus, [c["cv_accuracy"] for c in curve], marker=".", label=name)[0]
        acc_ax.axvline(m.tau, color=line.get_color(), linewidth=0.6, linestyle=":")
        n_ax.plot(taus, [c["n_relevant"] for c in curve], marker=".", color=line.get_color())
    acc_ax.set_xlabel("tau (ReliefF weight threshold)")
    acc_ax.set_ylabel("cross-validated accuracy")
    acc_ax.legend(fontsize=7)
    n_ax.set_xlabel("tau")
    n_ax.set_ylabel("relevant features (mean over folds)")
    n_ax.set_yscale("log")
    fig.suptitle("choosing tau per behaviour (dotted: chosen), cf. Figures 6.3 and 6.4", fontsize=9)
    return save_figure(fig, path, dpi=110, bbox_inches="tight")


def diagnostics_lines(results: dict[str, Any]) -> list[str]:
    """The report's section on why each accuracy is what it is (see afford.learning.diagnostics)."""
    rows = results["behaviours"]
    if not any(r.get("diagnostics") for r in rows.values()):
        return []
    noise = results.get("noise_ceiling") or {}
    lines = ["## Why the accuracy is what it is (held-out trials)", "",
             "Borderline: outcomes within 5% and 10% of the success threshold (of those simulated to the end), and "
             "the share a shortcut cut short. Noise ceiling: 1 - the share of trials whose outcome flips when "
             f"every object moves {noise.get('shift_m', 0.001) * 1000:g} mm, the robot turns "
             f"{noise.get('turn_deg', 0.1):g} degrees or the solver gets another seed "
             f"({noise.get('trials', 0)} test trials; - when not measured).", "",
             "| behaviour | accuracy | noise ceiling | within 5% | within 10% | cut short | errors near the "
             "threshold | errors: touched nothing / blocked / pushed through | calibration error |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in rows.items():
        d = r.get("diagnostics", {})
        b = d.get("borderline", {})
        a = d.get("error_anatomy", {})
        ceiling = (noise.get("ceiling") or {}).get(name)
        anatomy = " / ".join(f"{a[k]['errors']} of {a[k]['of']}" for k in ("touched nothing", "blocked",
                                                                             "pushed through") if k in a)
        lines.append(f"| {name} | {r['test_accuracy']:.1%} | {f'{ceiling:.1%}' if ceiling is not None else '-'} | "
                     f"{b.get('within_5pct', float('nan')):.1%} | {b.get('within_10pct', float('nan')):.1%} | "
                     f"{b.get('cut_short', float('nan')):.1%} | {d.get('borderline_error_share', float('nan')):.0%} | "
                     f"{anatomy} | {d.get('calibration_error', float('nan')):.3f} |")
    if any(r.get("learning_curve") for r in rows.values()):
        sizes = [p["train"] for p in next(r["learning_curve"] for r in rows.values() if r.get("learning_curve"))]
        lines += ["", "Learning curve (held-out accuracy against training trials):", "",
                  "| behaviour | " + " | ".join(f"{n:,}" for n in sizes) + " |",
                  "| --- |" + " --- |" * len(sizes)]
        for name, r in rows.items():
            lines.append(f"| {name} | " + " | ".join(f"{p['test_accuracy']:.1%}" for p in r.get("learning_curve", []))
                         + " |")
    lines += ["", "![reliability and learning curve](diagnostics.png)", ""]
    return lines


def write_report(model: AffordanceModel, results: dict[str, Any], folder: str | Path) -> Path:
    """model/, report.md, relevant_grids.png, tau_curves.png and results.json in folder."""
    out = Path(folder)
    model.save(out / "model")
    save_relevant_grids(model, out / "relevant_grids.png")
    save_tau_curves(model, out / "tau_curves.png")
    save_diagnostics(results, out / "diagnostics.png")
    (out / "results.json").write_text(json.dumps(results, indent=1))
    lines = [f"# Learning report: {results['trials']} trials ({results['train']} train, {results['test']} test)", "",
             "| behaviour | test accuracy | majority baseline | thesis (Fig. 6.2) | tau | thesis tau | SVM | relevant "
             "features | thesis (Table 6.2) | share | distance / phi / theta |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        acc = f"{r['test_accuracy']:.1%}" if r["test_accuracy"] is not None else "-"
        base = f"{r['majority_baseline']:.1%}" if r["majority_baseline"] is not None else "-"
        k = r["relevant_kinds"]
        lines.append(f"| {name} | {acc} | {base} | ~{thesis.ACCURACY:.0%} | {r['tau']:.4g} | {r['thesis_tau']} | "
                     f"{svm_label(r)} | "
                     f"{r['n_relevant']} | {r['thesis_n_relevant']} | {r['share_of_features']:.2%} | "
                     f"{k['distance']} / {k['phi']} / {k['theta']} |")
    lines += ["", "![relevant grids](relevant_grids.png)", "", "![tau curves](tau_curves.png)", "",
              "## Relevant angle intervals (degrees; thesis, move-forward: phi [80, 180], theta [-20, 20])", "",
              "| behaviour | phi | theta |", "| --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        a = r["relevant_angles_deg"]

        def fmt(runs: list[list[float]]) -> str:
            return ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in runs) or "-"

        lines.append(f"| {name} | {fmt(a['phi'])} | {fmt(a['theta'])} |")
    lines += ["",
              "## Perceptual economy (section 6.2; thesis for move-forward: "
              f"{thesis.ECONOMY['scan_saved']:.1%} of scanning, {thesis.ECONOMY['grids_saved']:.0%} of grids, "
              f"{thesis.ECONOMY['features_saved']:.0%} of features saved)", "",
              "| behaviour | scan rows | scanning saved | grids / in band | grids saved | features / on grids | "
              "features saved |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in results["behaviours"].items():
        e = r["perceptual_economy"]
        lines.append(f"| {name} | {e['scan_rows']} | {e['scan_saved']:.1%} | {e['grids']} / {e['band_grids']} | "
                     f"{e['grids_saved']:.1%} | {e['features']} / {e['features_on_grids']} | "
                     f"{e['features_saved']:.1%} |")
    lines.append("")
    lines += diagnostics_lines(results)
    if results.get("stages"):
        lines += ["## Stages (seconds; peak resident memory of this process and its workers)", "",
                  "| stage | seconds | peak memory |", "| --- | --- | --- |"]
        for stage, r in results["stages"].items():
            lines.append(f"| {stage} | {r['seconds']:.1f} | {r['peak_rss_mb']:,.0f} MB |")
        lines.append("")
    if results.get("svm_comparison"):
        lines += [f"## Classifiers compared (test accuracy; fit / predict seconds; trained on "
                  f"{results.get('comparison_train', results['train'])} of the training trials)", ""]
        for name, rows in results["svm_comparison"].items():
            lines += [f"### {name}", "", "| classifier | features | test accuracy | fit s | predict s |",
                      "| --- | --- | --- | --- | --- |"]
            for clf, r in rows.items():
                lines.append(f"| {clf} | {int(r['features'])} | {r['test_accuracy']:.1%} | {r['fit_s']:.3f} | "
                             f"{r['predict_s']:.4f} |")
            lines.append("")
    (out / "report.md").write_text("\n".join(lines))
    return out
