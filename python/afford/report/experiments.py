"""The reports of ``afford experiment``: the pictures and tables of the sweeps, the apertures,
body scaling, generalisation and the success criterion."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.generalisation import accuracy_grid
from afford.experiments.sweeps import (
    SweepResult,
    centimetres,
)
from afford.pictures.figures import save_figure, subplots


def save_sweep_picture(path: str | Path, result: SweepResult) -> Path:
    """Predicted beside true, in the thesis's marks: circles where the behaviour is afforded, filled
    squares where it is not; cells where the two differ are ringed in red on both panels."""
    s = result.sweep
    X, Y = np.meshgrid(s.x_values, s.y_values)
    fig, axes = subplots(1, 2, figsize=(9, 4), dpi=120, sharey=True)
    wrong = result.predicted != result.true
    for ax, grid, title in ((axes[0], result.predicted, "predicted"), (axes[1], result.true, "true (simulated)")):
        ax.plot(X[grid], Y[grid], "o", markerfacecolor="none", markeredgecolor="tab:green", markersize=7)
        ax.plot(X[~grid], Y[~grid], "s", color="0.15", markersize=6)
        ax.plot(X[wrong], Y[wrong], "o", markerfacecolor="none", markeredgecolor="tab:red", markersize=12)
        ax.set_title(f"{title}", fontsize=9)
        ax.set_xlabel(s.x_label)
    axes[0].set_ylabel(s.y_label)
    fig.suptitle(f"{s.name} (cf. Figure {s.figure}), {result.behaviour}: agreement {result.agreement:.0%}",
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def save_aperture_picture(path: str | Path, result: SweepResult, robot_width: float) -> Path:
    """Predicted and true traversability against gap width, with the robot's width (Figure 6.17)."""
    w = np.asarray(result.sweep.x_values)
    fig, ax = subplots(figsize=(7, 3), dpi=120)
    ax.step(w * 100, result.true[0].astype(int) + 0.02, where="mid", label="true (simulated)", color="tab:blue")
    ax.step(w * 100, result.predicted[0].astype(int) - 0.02, where="mid", label="predicted", color="tab:orange")
    ax.axvline(robot_width * 100, color="0.3", linestyle="--", label=f"robot width {robot_width * 100:.0f} cm")
    ax.set_yticks([0, 1], ["not afforded", "afforded"])
    ax.set_xlabel("gap width (cm)")
    ax.set_title(f"{result.behaviour} through a gap between two boxes (cf. Figure 6.17)", fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    return save_figure(fig, path)


def format_systematic(r: dict[str, Any]) -> str:
    lines = [f"{'sweep':28s} {'figure':>7s} {'agreement':>10s} {'afforded (pred / true)':>24s}"]
    for name, s in r["sweeps"].items():
        p, t = np.asarray(s["predicted"]), np.asarray(s["true"])
        lines.append(f"{name:28s} {s['figure']:>7s} {s['agreement']:>10.0%} {f'{p.mean():.0%} / {t.mean():.0%}':>24s}")
    lines.append(f"{'all':28s} {'':>7s} {r['agreement']:>10.0%}")
    return "\n".join(lines)


def format_apertures(r: dict[str, Any]) -> str:
    cm = centimetres
    return (f"critical gap width: predicted {cm(r['critical_width_predicted_m'])}, "
            f"true {cm(r['critical_width_true_m'])}, robot width {cm(r['robot_width_m'])}; "
            f"agreement {r['agreement']:.0%} over {len(r['x_values'])} widths")


def format_body_scaling(result: dict[str, Any]) -> str:
    """Body scaling's table: each robot's critical gap width, predicted beside true."""
    def cm(v: float | None) -> str:
        return centimetres(v, unit="")

    lines = [f"{'width scale':>11s} {'body (cm)':>10s} {'critical: predicted':>20s} {'true (cm)':>10s} "
             f"{'ratio pred / true':>18s} {'agreement':>10s}"]
    for r in result["robots"]:
        ratio = "/".join("-" if v is None else f"{v:.2f}" for v in (r["ratio_predicted"], r["ratio_true"]))
        lines.append(f"{r['scale']:>11g} {r['body_width_m'] * 100:>10.1f} {cm(r['critical_width_predicted_m']):>20s} "
                     f"{cm(r['critical_width_true_m']):>10s} {ratio:>18s} {r['agreement']:>10.0%}")
    return "\n".join(lines)


def save_body_scaling_picture(path: str | Path, result: dict[str, Any]) -> Path:
    """Critical gap width against body width, predicted and true, beside the line width = body."""
    rows = result["robots"]
    body = np.array([r["body_width_m"] for r in rows]) * 100
    fig, ax = subplots(figsize=(5.5, 4.2), dpi=120)
    for key, marker, label in (("critical_width_true_m", "o", "true (simulated)"),
                               ("critical_width_predicted_m", "s", "predicted (learned from scratch)")):
        vals = np.array([np.nan if r[key] is None else r[key] * 100 for r in rows])
        ax.plot(body, vals, marker, markersize=8, label=label, markerfacecolor="none" if marker == "o" else None)
    lo, hi = min(body) * 0.8, max(body) * 1.3
    ax.plot([lo, hi], [lo, hi], "--", color="0.5", label="gap = body width")
    ax.set(xlabel="robot width (cm)", ylabel="critical gap width (cm)")
    ax.set_title("Is the perceived aperture body-scaled?", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def format_generalisation(result: dict[str, Any]) -> str:
    """The accuracy grid beside the thesis's, cell by cell (afford / thesis, %)."""
    short = {"box": "box", "sphere": "sphere", "upright-cylinder": "upright", "lying-cylinder": "lying"}
    cats = result["categories"]
    lines = [f"{'case':>4s}  {'trained on':34s}" + "".join(f"{short[c]:>15s}" for c in cats)]
    grid = accuracy_grid(result)
    for k, (case, theirs) in enumerate(zip(result["cases"], result["thesis"], strict=True)):
        names = ", ".join(short[c] for c in case["train"]) or "(nothing)"
        ours = [f"{v:.1f}" if np.isfinite(v) else "-" for v in grid[k]]
        cells = "".join(f"{f'{ours[j]} / {theirs[j]:g}':>15s}" for j in range(len(cats)))
        lines.append(f"{k + 1:>4d}  {names:34s}{cells}")
    lines.append("cells: afford / thesis accuracy (%)")
    return "\n".join(lines)


def save_generalisation_picture(path: str | Path, result: dict[str, Any]) -> Path:
    """The accuracy grid as a heat map beside the thesis's Table 6.4."""
    short = ["box", "sphere", "upright", "lying"]
    fig, axes = subplots(1, 2, figsize=(9, 6.2), dpi=120, sharey=True)
    labels = [", ".join(s[:3] for s in c["train"]) or "-" for c in result["cases"]]
    for ax, grid, title in ((axes[0], accuracy_grid(result), "afford"),
                            (axes[1], np.asarray(result["thesis"], dtype=float), "thesis, Table 6.4")):
        ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                ax.text(j, i, f"{grid[i, j]:.0f}" if np.isfinite(grid[i, j]) else "-", ha="center", va="center",
                        fontsize=7)
        ax.set_xticks(range(4), short, fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("test objects")
    axes[0].set_yticks(range(len(labels)), [f"{k + 1}: {s}" for k, s in enumerate(labels)], fontsize=7)
    axes[0].set_ylabel("training objects")
    fig.suptitle(f"Generalisation of {result['behaviour']}: accuracy (%) on each category", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def _criterion_rows(result: dict[str, Any]) -> list[tuple[str, ...]]:
    """Per fraction: the means over the behaviours of held-out accuracy, balanced accuracy, the
    base rate and the majority baseline, the linear SVMs' (when tested), and move-forward's."""
    rows: list[tuple[str, ...]] = []
    for r in result["fractions"]:
        b = r["behaviours"]
        majority = np.mean([v["majority_baseline"] for v in b.values()])
        linear = (f"{np.mean([v['accuracy'] for v in r['linear'].values()]):.1%} / "
                  f"{np.mean([v['balanced_accuracy'] for v in r['linear'].values()]):.1%}") if "linear" in r else "-"
        mf = b.get("move-forward")
        forward = (f"{mf['accuracy']:.1%} / {mf['balanced_accuracy']:.1%} / {mf['base_rate']:.0%}" if mf else "-")
        rows.append((f"{r['fraction']:g}" + (" (thesis)" if r["fraction"] == result["store_fraction"] else ""),
                     f"{r['mean_accuracy']:.1%}", f"{r['mean_balanced_accuracy']:.1%}", f"{r['mean_base_rate']:.0%}",
                     f"{majority:.1%}", linear, forward))
    return rows


_CRITERION_HEADER = ("success at (of free space)", "accuracy", "balanced accuracy", "succeeded", "majority baseline",
                     "linear SVM: accuracy / balanced", "move-forward: accuracy / balanced / succeeded")


def _criterion_note(result: dict[str, Any]) -> str:
    a = result["agreement_at_store_fraction"]
    return (f"{result['train']:,} training and {result['test']:,} held-out trials of {result['store']}, "
            f"{result['kernel']} SVM{' with mirror images' if result['mirror'] else ''}; means over the "
            f"{len(result['behaviours'])} behaviours. {result['resimulated']:,} of {result['outcomes']:,} outcomes, "
            f"cut short by a shortcut, were simulated again in full; relabelled at {result['store_fraction']:g}, "
            f"{a['all']:.2%} of the stored labels are unchanged.")


def format_criterion(result: dict[str, Any]) -> str:
    """The success criterion's effect as a text table (afford experiment criterion)."""
    rows: list[tuple[str, ...]] = [_CRITERION_HEADER, *_criterion_rows(result)]
    widths = [max(len(r[k]) for r in rows) for k in range(len(_CRITERION_HEADER))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join([*lines, _criterion_note(result)])


def criterion_markdown(result: dict[str, Any]) -> str:
    """The success criterion's effect as the documentation's table, beside the thesis's ~94%."""
    from afford import thesis

    lines = ["| " + " | ".join(_CRITERION_HEADER) + " |", "|" + " --- |" * len(_CRITERION_HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in _criterion_rows(result)]
    lines.append(f"| thesis (0.8) | ~{thesis.ACCURACY:.0%} | - | - | - | - | - |")
    return "\n".join(lines) + f"\n\n*{_criterion_note(result)}*"


def save_criterion_picture(path: str | Path, result: dict[str, Any]) -> Path:
    """Held-out accuracy and balanced accuracy against the criterion's fraction: each behaviour
    (thin), their mean (thick) and the majority baseline's mean (dashed), beside the thesis's ~94%
    at its criterion."""
    from afford import thesis

    fractions = [r["fraction"] for r in result["fractions"]]
    fig, axes = subplots(1, 2, figsize=(9.5, 4.0), dpi=120, sharey=True)
    for ax, key, title in ((axes[0], "accuracy", "held-out accuracy"),
                           (axes[1], "balanced_accuracy", "balanced accuracy (mean recall of the two outcomes)")):
        for name in result["behaviours"]:
            ax.plot(fractions, [r["behaviours"][name][key] * 100 for r in result["fractions"]], "-", color="0.75",
                    linewidth=0.8)
        ax.plot(fractions, [r[f"mean_{key}"] * 100 for r in result["fractions"]], "o-", color="C0", linewidth=2,
                label="mean of the behaviours")
        if key == "accuracy":
            ax.plot(fractions, [np.mean([b["majority_baseline"] for b in r["behaviours"].values()]) * 100
                                for r in result["fractions"]], "--", color="C3", label="majority baseline (mean)")
        ax.plot([result["store_fraction"]], [thesis.ACCURACY * 100], "*", color="k", markersize=12,
                label=f"thesis ~{thesis.ACCURACY:.0%} (at {result['store_fraction']:g})")
        ax.set(xlabel="success: at least this fraction of the free-space displacement")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="center left")  # the middle of the panel is empty
    axes[0].set_ylabel("%")
    fig.suptitle("Is the success criterion the gap? Each labelling learned the same way", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
