"""The report of ``afford reproduce``: chapter 6's tables and figures beside the thesis's, as
Markdown and one offline HTML page, its 3-D views, and the summary the command prints."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.sweeps import centimetres


def write_views(folder: Path, store: Path) -> dict[str, str]:
    """views/navigation.html (the navigation run under a time slider) and views/trial-0.html (the
    first complex exploration trial's seven behaviours): offline 3-D views, paths relative to
    folder; none without the viewer extra."""
    from afford.pictures import viewer

    try:
        viewer.plotly_objects()
    except ImportError:  # without the viewer extra (setup.sh installs it) the report links no views
        return {}
    views = {"navigation": "views/navigation.html", "trial": "views/trial-0.html"}
    viewer.save_html(viewer.run_figure(folder / "navigation"), folder / views["navigation"])
    viewer.save_html(viewer.trial_figure(store, 0), folder / views["trial"])
    return views


def summary(results: dict[str, Any], out: str | Path) -> str:
    """A few lines a newcomer can read: what was done, and what the robot learned."""
    r = results
    learning = r["learning"]["behaviours"]
    mf = learning.get("move-forward", {})
    lying = next((c for c in r["generalisation"]["cases"] if c["train"] == ["lying-cylinder"]), None)
    nav, base = r["navigation"], r["navigation"].get("baseline", {})
    ap = r["apertures"]
    cm = centimetres
    lines = [
        "afford taught a simulated Kurt3D robot what its surroundings afford, from physics alone:",
        f"  * it explored {r['complex_exploration']['trials']} cluttered scenes and "
        f"{r['simple_exploration']['trials']} one-object scenes, trying its 7 behaviours in each;",
        f"  * from 35,100 range-image features per scan it kept {mf.get('n_relevant', '-')} for move-forward "
        f"and predicts it {_pct(mf.get('test_accuracy'))} right on unseen scenes "
        f"(always guessing the commoner outcome: {_pct(mf.get('majority_baseline'))});",
    ]
    if lying and lying["accuracy"].get("box") is not None:
        acc = lying["accuracy"]
        lines.append(f"  * trained on lying cylinders alone, it judges boxes {_pct(acc['box'])}, spheres "
                     f"{_pct(acc['sphere'])} and upright cylinders {_pct(acc['upright-cylinder'])} right;")
    lines += [
        f"  * in the cluttered room it got {nav['progress_m']:.1f} m along, pushing {nav['pushed']} objects out of its "
        f"way; obstacle avoidance got {base.get('progress_m', 0.0):.1f} m;",
        "  * it never measured a width, yet the narrowest gap it calls passable is "
        f"{cm(ap['critical_width_predicted_m'])} (the physics: {cm(ap['critical_width_true_m'])}; its body: "
        f"{cm(ap['robot_width_m'])}).",
        f"Every table and figure beside the thesis's: {Path(out) / 'report.html'} "
        f"({r['seconds']['total'] / 60:.1f} min).",
    ]
    if r.get("views"):
        lines.append("In 3-D, in any browser: " + " and ".join(str(Path(out) / v) for v in r["views"].values()) +
                     f" (or `afford view {Path(out) / 'navigation'}`).")
    return "\n".join(lines)


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}%"


def _number(v: object) -> str:
    return f"{v:.2f}" if isinstance(v, float) else str(v)


def _points(ours: float | None, theirs: float | None) -> str:
    """The difference in percentage points, signed."""
    if ours is None or theirs is None:
        return "-"
    return f"{100 * (ours - theirs):+.1f} pt"


def report_markdown(folder: str | Path, r: dict[str, Any]) -> str:
    """The report of a reproduction's results (figures referred to by paths relative to folder)."""
    sizes = r["sizes"]
    L: list[str] = ["# afford: chapter 6 of Uğur (2006), reproduced", ""]
    if sizes["complex_trials"] < 3000:
        L += ["*A quick run: smaller than the thesis's experiments, so its figures are not the thesis's.*", ""]
    L += [stages_table(r)]
    for section in (_exploration, _learning, _generalisation, _systematic, _navigation, _beyond):
        L += section(r)
    return "\n".join(L)


def _exploration(r: dict[str, Any]) -> list[str]:
    """Tables 6.1 and 6.3: what exploring found."""
    from afford import thesis

    L: list[str] = []
    L += ["", "## Exploration (Tables 6.1 and 6.3)", "",
          "Move-forward success per category in the simple environment:", "",
          "| category | afford | thesis (Table 6.3) | difference |", "| --- | --- | --- | --- |"]
    by = r["simple_exploration"].get("by_category", {})
    for cat, theirs in thesis.TABLE_6_3.items():
        ours = by.get(cat, {}).get("move_forward_success")
        L.append(f"| {cat} | {_pct(ours)} | {_pct(theirs)} | {_points(ours, theirs)} |")
    L += ["", "Success rate per behaviour in the complex environment: " + ", ".join(
        f"{k} {_pct(v)}" for k, v in r["complex_exploration"]["success_rate"].items()), ""]
    return L


def _learning(r: dict[str, Any]) -> list[str]:
    """Figure 6.2, Table 6.2, section 6.2: what was learned, and its diagnostics."""
    from afford import thesis

    L: list[str] = []
    learning = r["learning"]
    L += [f"## Learning (Figure 6.2, Table 6.2): {learning['train']} train, {learning['test']} test trials", "",
          f"| behaviour | test accuracy | thesis (~{thesis.ACCURACY:.0%}) | difference | majority baseline | "
          f"tau (thesis) | relevant features (thesis) | share (thesis: <= {thesis.MAX_SHARE:.1%}) |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, b in learning["behaviours"].items():
        L.append(f"| {name} | {_pct(b['test_accuracy'])} | {_pct(thesis.ACCURACY)} | "
                 f"{_points(b['test_accuracy'], thesis.ACCURACY)} | {_pct(b['majority_baseline'])} | "
                 f"{b['tau']:.3g} ({b['thesis_tau']}) | {b['n_relevant']} ({b['thesis_n_relevant']}) | "
                 f"{b['share_of_features']:.2%} |")
    e = learning["behaviours"].get("move-forward", {}).get("perceptual_economy")
    if e:
        L += ["", "Perceptual economy of move-forward (section 6.2):", "",
              "| level | afford | thesis | difference |", "| --- | --- | --- | --- |",
              *(f"| {label} saved | {_pct(e[key])} | {_pct(thesis.ECONOMY[key])} | "
                f"{_points(e[key], thesis.ECONOMY[key])} |"
                for label, key in (("scanning", "scan_saved"), ("grids", "grids_saved"),
                                   ("features", "features_saved")))]
    from afford.report.learning import diagnostics_lines

    L += [""] + [line.replace("](diagnostics.png)", "](learning/diagnostics.png)")
                 for line in diagnostics_lines(learning)]
    L += ["", "![Relevant grids per behaviour (Figure 6.5)](learning/relevant_grids.png)", "",
          "![Cross-validated accuracy against tau (Figures 6.3, 6.4)](learning/tau_curves.png)", ""]
    return L


def _generalisation(r: dict[str, Any]) -> list[str]:
    """Table 6.4: learning from some categories, tested on the others."""
    from afford import thesis
    from afford.experiments.generalisation import accuracy_grid

    L: list[str] = []
    g = r["generalisation"]
    grid = accuracy_grid(g)
    thesis_grid = np.asarray(thesis.TABLE_6_4, dtype=float)
    ok = np.isfinite(grid)
    L += ["## Generalisation (Table 6.4)", "",
          f"Mean absolute difference from the thesis over {int(ok.sum())} cells: "
          f"{np.mean(np.abs(grid[ok] - thesis_grid[ok])):.1f} points (cells: afford / thesis, %; '-': too few "
          f"trials of one outcome in that training set to learn from).", "",
          "| case | trained on | box | sphere | upright cylinder | lying cylinder |",
          "| --- | --- | --- | --- | --- | --- |"]
    for k, case in enumerate(g["cases"]):
        cells = " | ".join(("-" if not np.isfinite(grid[k, j]) else f"{grid[k, j]:.1f}") + f" / {thesis_grid[k, j]:g}"
                           for j in range(4))
        L.append(f"| {k + 1} | {', '.join(case['train']) or '(nothing)'} | {cells} |")
    L += ["", "![Generalisation](generalisation/generalisation.png)", ""]
    return L


def _systematic(r: dict[str, Any]) -> list[str]:
    """Figures 6.7-6.12: move-forward predicted beside simulated."""
    L: list[str] = []
    sy = r["systematic"]
    L += ["## Systematic analyses (Figures 6.7-6.12), move-forward predicted beside simulated", "",
          f"Agreement over every configuration: {_pct(sy['agreement'])} (the thesis shows predictions only).", "",
          systematic_table(r)]
    L += [""] + [f"![{name}](systematic/{name}.png)" for name in sy["sweeps"]] + [""]
    return L


def _navigation(r: dict[str, Any]) -> list[str]:
    """Figure 6.13 and the rooms never seen (beyond the thesis), and the 3-D views."""
    L: list[str] = []
    nav = r["navigation"]
    base = nav.get("baseline", {})
    L += ["## Navigation in the cluttered room (Figure 6.13)", "",
          "| | learned affordances | obstacle-avoidance baseline |", "| --- | --- | --- |"]
    for key, label in (("progress_m", "progress along +x (m)"), ("distance_m", "distance travelled (m)"),
                       ("steps", "steps"), ("stalls", "stalls"), ("random_turns", "random turns"),
                       ("pushed", "spheres and lying cylinders pushed"),
                       ("blocking_contacts", "contacts with boxes, upright cylinders, walls"), ("stuck", "stuck")):
        L.append(f"| {label} | {_number(nav.get(key))} | {_number(base.get(key))} |")
    L += ["", "![Navigation](navigation/trajectory.png)", ""]
    if r.get("evaluation"):
        from afford.report.evaluation import evaluation_table

        ev = r["evaluation"]
        L += ["## Rooms never seen (beyond the thesis): a patrol beside the baseline and the oracle", "",
              evaluation_table(ev), ""] + [f"![cluttered_room({s})](evaluation/room-{s}.png)" for s in ev["seeds"]]
        L += [""]
    if r.get("views"):
        # Named, not linked: the views (5-11 MB each) stay in the run's folder, and a copy of the
        # report (such as docs/reproduction/) is not left with links to files it does not hold.
        L += ["In 3-D (offline, any browser), in the run's folder: `" + r["views"]["navigation"] +
              "` (the navigation run under a time slider) and `" + r["views"]["trial"] +
              "` (the first exploration trial's seven behaviours).", ""]
    return L


def _beyond(r: dict[str, Any]) -> list[str]:
    """Figure 6.17 (apertures) and body scaling (beyond the thesis)."""
    L: list[str] = []
    ap = r["apertures"]
    cm = centimetres
    L += ["## Apertures (Figure 6.17)", "",
          f"Critical gap: predicted {cm(ap['critical_width_predicted_m'])}, simulated "
          f"{cm(ap['critical_width_true_m'])}, robot width {cm(ap['robot_width_m'])} (the thesis: the real robot "
          f"perceived traversable apertures correctly). Agreement {_pct(ap['agreement'])}.", "",
          "![Apertures](apertures/apertures.png)", ""]
    L += ["## Body scaling (beyond the thesis)", "", body_scaling_table(r)]
    L += ["", "![Body scaling](body_scaling/body_scaling.png)", ""]
    return L


def markdown_to_html(text: str, folder: Path) -> str:
    """The report's own small markdown (headings, tables, images, paragraphs) as one HTML page with
    the figures embedded."""
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>afford: chapter 6 reproduced</title>",
           "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px}"
           "img{max-width:100%}</style></head><body>"]
    rows: list[list[str]] = []

    def flush() -> None:
        if rows:
            head, *body = rows
            out.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in head) + "</tr>")
            out.extend("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in body)
            out.append("</table>")
            rows.clear()

    for line in text.split("\n"):
        if line.startswith("|"):
            cells = [html.escape(c.strip()) for c in line.strip("|").split("|")]
            if not all(re.fullmatch(r"-+", c) for c in cells):
                rows.append(cells)
            continue
        flush()
        m = re.fullmatch(r"!\[(.*)\]\((.*)\)", line)
        if m:
            path = folder / m.group(2)
            if path.is_file():
                data = base64.b64encode(path.read_bytes()).decode("ascii")
                out.append(f"<p><img alt='{html.escape(m.group(1))}' src='data:image/png;base64,{data}'></p>")
            else:
                out.append(f"<p>(missing figure: {html.escape(m.group(2))})</p>")
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{html.escape(line[level:].strip())}</h{level}>")
        elif line.strip():
            out.append(f"<p>{html.escape(line)}</p>")
    flush()
    out.append("</body></html>")
    return "\n".join(out)


def write_reproduction_report(folder: str | Path, results: dict[str, Any]) -> tuple[Path, Path]:
    """report.md and report.html in folder."""
    folder = Path(folder)
    text = report_markdown(folder, results)
    md, page = folder / "report.md", folder / "report.html"
    md.write_text(text + "\n")
    page.write_text(markdown_to_html(text, folder))
    return md, page


def stages_table(r: dict[str, Any]) -> str:
    """How long each stage took beside the CPU time the hypervisor took meanwhile (report.md and
    the README's reproduce-stages block)."""
    sizes, sec, stolen = r["sizes"], r["seconds"], r.get("cpu_stolen", {})

    def steal(k: str) -> str:
        return "-" if stolen.get(k) is None else f"{stolen[k]:.0%}"

    m = r.get("machine")
    on = f" on {m['cores']} cores of an {m['cpu']} ({m['date']})" if m else ""
    lines = [f"Complex exploration {sizes['complex_trials']:,} trials ({sizes['complex_train']:,} to train), simple "
             f"{sizes['simple_trials']:,}; whole run {sec['total'] / 60:.1f} min{on}, while the hypervisor took "
             f"{steal('total')} of this machine's CPU time for others.", "",
             "| stage | seconds | CPU time taken by the hypervisor |", "| --- | --- | --- |"]
    resumed = {"complex exploration": r["complex_exploration"], "simple exploration": r["simple_exploration"]}
    for k, v in sec.items():
        if k == "total":
            continue
        note = ""
        if k in resumed and resumed[k].get("skipped"):
            note = f" ({resumed[k]['skipped']} trials were already in the store and resumed)"
        lines.append(f"| {k} | {v:.0f}{note} | {steal(k)} |")
    return "\n".join(lines)


def systematic_table(r: dict[str, Any]) -> str:
    """Each sweep of 6.4: agreement with the physics and the afforded shares (report.md, README)."""
    lines = ["| sweep | figure | agreement with the physics | afforded: predicted / true |",
             "| --- | --- | --- | --- |"]
    for name, sw in r["systematic"]["sweeps"].items():
        p, t = np.asarray(sw["predicted"]), np.asarray(sw["true"])
        lines.append(f"| {name} | {sw['figure']} | {_pct(sw['agreement'])} | {_pct(p.mean())} / {_pct(t.mean())} |")
    return "\n".join(lines)


def body_scaling_table(r: dict[str, Any]) -> str:
    """Each robot width's critical gap, predicted and simulated (report.md, README)."""
    from afford.experiments.sweeps import centimetres as cm

    def ratio(v: float | None) -> str:
        return "-" if v is None else f"{v:.2f}"

    lines = ["| width scale | body width | critical gap: predicted | simulated | predicted / body | simulated / body | "
             "agreement |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for row in r["body_scaling"]["robots"]:
        lines.append(f"| {row['scale']:g} | {cm(row['body_width_m'])} | {cm(row['critical_width_predicted_m'])} | "
                     f"{cm(row['critical_width_true_m'])} | {ratio(row['ratio_predicted'])} | "
                     f"{ratio(row['ratio_true'])} | {_pct(row.get('agreement'))} |")
    return "\n".join(lines)


def apertures_sentence(r: dict[str, Any]) -> str:
    """The apertures' figures in a sentence (README)."""
    from afford.experiments.sweeps import centimetres as cm

    ap = r["apertures"]
    n = len(ap["x_values"])
    return (f"The robot never measured a width, yet the model's critical gap is "
            f"{cm(ap['critical_width_predicted_m'])}, against the simulated {cm(ap['critical_width_true_m'])} and "
            f"Kurt3D's {cm(ap['robot_width_m'])} body width; {round(ap['agreement'] * n)} of {n} widths agree.")


def table_6_3(r: dict[str, Any]) -> str:
    """Move-forward's success per category in the simple environment beside Table 6.3 (README)."""
    from afford import thesis

    by = r["simple_exploration"].get("by_category", {})
    lines = ["| category | afford | trials | thesis Table 6.3 |", "| --- | --- | --- | --- |"]
    for cat, theirs in thesis.TABLE_6_3.items():
        ours = by.get(cat, {})
        lines.append(f"| {cat} | {_pct(ours.get('move_forward_success'))} | {ours.get('trials', 0):,} | "
                     f"{_pct(theirs)} |")
    return "\n".join(lines)


def generalisation_sentence(r: dict[str, Any]) -> str:
    """Table 6.4 in two sentences (README): the lying-cylinder-only case beside the thesis's, and
    how many cells lie within 5 points of the thesis."""
    from afford import thesis
    from afford.experiments.generalisation import accuracy_grid

    g = r["generalisation"]
    ours, theirs = np.asarray(accuracy_grid(g)), np.asarray(thesis.TABLE_6_4)
    cats = g["categories"]
    k = next(i for i, c in enumerate(g["cases"]) if c["train"] == ["lying-cylinder"])
    others = [j for j, c in enumerate(cats) if c != "lying-cylinder"]
    off = np.abs(ours - theirs) > 5
    far = [f"case {i + 1}'s {cats[j]} ({ours[i, j]:.1f}% against {theirs[i, j]:.1f}%)" for i, j in np.argwhere(off)]
    return (f"Trained on lying cylinders alone (case {k + 1}), afford predicts "
            + ", ".join(f"{cats[j]} {ours[k, j]:.1f}%" for j in others) + " right (the thesis: "
            + ", ".join(f"{theirs[k, j]:.1f}" for j in others) + f"). afford lies within 5 points of the thesis in "
            f"{int((~off).sum())} of {off.size} cells" + (f"; the others: {'; '.join(far)}." if far else "."))
