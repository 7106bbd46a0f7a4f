"""The package as installed: generated stubs in sync, mypy clean, and the build's message when a
system library is missing."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import afford
from afford import docs

ROOT = Path(__file__).resolve().parents[2]


def test_version_matches_pyproject() -> None:
    import tomllib

    assert afford.__version__ == tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]


def test_shipped_worlds_are_installed() -> None:
    names = {p.stem for p in afford.worlds_dir().glob("*.xml")}
    assert {"empty_arena", "simple_arena", "complex_arena"} <= names
    assert (afford.worlds_dir() / "library" / "objects.xml").is_file()


def test_stubs_are_generated_and_current(tmp_path: Path) -> None:
    """python/afford/_core.pyi is pybind11-stubgen's output for the built module (regenerate with
    `pybind11-stubgen afford._core -o python --numpy-array-use-type-var` after changing bindings)."""
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "afford._core", "-o", str(tmp_path),
                    "--numpy-array-use-type-var"], check=True, capture_output=True)
    generated = (tmp_path / "afford" / "_core.pyi").read_text()
    assert generated == (ROOT / "python" / "afford" / "_core.pyi").read_text()


def test_mypy_strict_passes() -> None:
    done = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                           str(ROOT / "python" / "afford")], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("hide,package", [("ode", "libode-dev"), ("tinyxml2", "libtinyxml2-dev")])
def test_missing_system_library_is_named(tmp_path: Path, hide: str, package: str) -> None:
    """Configuring the build where a library's pkg-config file is absent says which package to install."""
    cmake = shutil.which("cmake")
    assert cmake, "cmake is installed by the test command"
    # A pkg-config search path holding every .pc file but the hidden one.
    pc_dir = tmp_path / "pc"
    pc_dir.mkdir()
    found = subprocess.run(["pkg-config", "--variable", "pc_path", "pkg-config"], capture_output=True, text=True)
    for d in found.stdout.strip().split(":"):
        for pc in Path(d).glob("*.pc") if Path(d).is_dir() else []:
            if pc.stem != hide:
                (pc_dir / pc.name).symlink_to(pc)
    env = {"PATH": "/usr/bin:/bin", "PKG_CONFIG_LIBDIR": str(pc_dir), "PKG_CONFIG_PATH": ""}
    args = [cmake, "-S", str(ROOT), "-B", str(tmp_path / "build"), "-DAFFORD_BUILD_TESTS=OFF"]
    if hide == "tinyxml2":  # its CMake package config would be found without pkg-config
        args.append("-DCMAKE_DISABLE_FIND_PACKAGE_tinyxml2=ON")
    done = subprocess.run(args, capture_output=True, text=True, env=env)
    assert done.returncode != 0
    said = " ".join((done.stdout + done.stderr).split())  # cmake wraps long messages
    assert f"apt-get install {package}" in said


def test_python_sources_pass_ruff() -> None:
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--config", str(ROOT / "pyproject.toml"),
                           str(ROOT / "python"), str(ROOT / "tests" / "python")], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_readme_benchmark_table_is_regenerated_between_its_markers(tmp_path: Path) -> None:
    from afford.bench.table import BEGIN, END, markdown, update_readme

    results = {"features": {"afford_full_ms": 2.0, "afford_relevant_ms": 0.25, "numpy_ms": 140.0,
                            "afford_vs_numpy": 70.0, "relevant_grids": 45},
               "relieff": {"n": 2000, "d": 35100, "k": 10, "jobs": 2, "afford_s": 4.0, "skrebate_s": 36.0,
                           "skrebate_s_at_full_size": 23400.0, "skrebate_n": 250, "skrebate_d": 3510,
                           "speedup_at_full_size": 5850.0},
               "scan": {"scenes": {"40": {"afford_ms": 7.49, "anchor_embree16_ms": 10.200000000000001,
                                          "afford_vs_anchor_embree16": 1.3618, "ode_ms": 304.8,
                                          "afford_vs_ode": 40.7}}},
               "physics": {"ratio_us_per_substep_vs_anchor": {"10": 1.4876}, "us_per_substep": {"10": 120.8},
                           "anchor": {"dt_0.01": {"10": {"us_per_step": 81.30000000000001}}}}}
    table = markdown(results)
    # Anchor figures as measured, printed to a tenth (not the float's every digit).
    assert ("| 720 x 720 scan, 40 objects, one thread | 7.49 ms | Embree coherent (anchor) 10.2 ms | "
            "1.36x faster |") in table
    assert ("| physics substep, Kurt3D and 10 objects | 121 us | physbench (anchor) 81.3 us | "
            "1.49x the anchor's time |") in table
    assert "| 35,100 features from a scan, one thread | 2.00 ms | numpy 140 ms | 70x faster |" in table
    assert "skrebate 6.5 h (n^2 d from 250 x 3510) | 5850x faster |" in table
    # A ratio below one reads as slower, not as "0.87x faster".
    slower = dict(results["scan"]["scenes"]["40"], afford_ms=8.42, anchor_embree16_ms=7.3,
                  afford_vs_anchor_embree16=7.3 / 8.42)
    assert "| Embree coherent (anchor) 7.3 ms | 1.15x slower |" in markdown({"scan": {"scenes": {"40": slower}}})
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nbefore\n{BEGIN}\nold table\n{END}\nafter\n")
    update_readme(readme, results)
    text = readme.read_text()
    assert text == f"# x\n\nbefore\n{BEGIN}\n{table}\n{END}\nafter\n"
    readme.write_text("no markers\n")
    with pytest.raises(ValueError, match="bench:begin"):
        update_readme(readme, results)


def test_the_readme_learning_scaling_table_is_generated_from_the_committed_bench_results() -> None:
    """The README's scaling table is what `afford bench learn --readme` makes of the committed
    bench/results/learn.json, and those results meet the goals the README states: 8,000 training
    trials in at most 3 minutes and 4 GB, and every size learned both ways within 0.5 points."""
    import json

    from afford.bench import learn
    from afford.bench.table import block

    results = json.loads((ROOT / "bench" / "results" / "learn.json").read_text())
    assert block(docs.home(ROOT, "bench-learn"), learn.BEGIN, learn.END) == learn.markdown(results)
    by_size = {s["n_train"]: s for s in results["sizes"]}
    assert set(by_size) == {2000, 4000, 8000} and all(s["n_test"] == 2000 for s in results["sizes"])
    big = by_size[8000]
    assert big["seconds"] <= 180 and big["peak_rss_mb"] <= 4096
    assert len(big["test_accuracy"]) == 7
    rows = learn.side_by_side(results)
    assert [r["n_train"] for r in rows] == [2000, 4000]
    assert all(abs(r["points"]) <= 0.5 for r in rows), rows
    assert {"cores", "cpu", "date"} <= set(results["machine"])


def test_the_readme_references_table_is_generated_from_the_committed_references() -> None:
    """The README's references table is what `afford bench learn --readme` makes of the committed
    bench/results/learn-references.json, and that run learned what the timing run did: the same
    store, split and sizes, and the same linear SVMs' accuracies to the last digit (they do not
    depend on the machine)."""
    import json

    from afford.bench import learn
    from afford.bench.table import block

    refs = json.loads((ROOT / "bench" / "results" / "learn-references.json").read_text())
    timed = json.loads((ROOT / "bench" / "results" / "learn.json").read_text())
    assert (block(docs.home(ROOT, "bench-learn-references"), learn.REFERENCES_BEGIN, learn.REFERENCES_END)
            == learn.references_markdown(refs))
    for key in ("store_command", "split_seed", "n_test"):
        assert refs[key] == timed[key], key
    assert [s["n_train"] for s in refs["sizes"]] == [s["n_train"] for s in timed["sizes"]]
    for r, t in zip(refs["sizes"], timed["sizes"], strict=True):
        assert r["test_accuracy"] == t["test_accuracy"], r["n_train"]
        for kind in ("trees_relevant_features", "trees_exact_scene"):
            assert set(r["references"][kind]) == set(t["test_accuracy"]), kind
            assert all(0.5 < v <= 1 for v in r["references"][kind].values()), kind
    # A run without references writes no references file rather than an empty one.
    bare = {**timed, "sizes": [{k: v for k, v in t.items() if k != "references"} for t in timed["sizes"]]}
    with pytest.raises(ValueError, match="computed no references"):
        learn.references_payload(bare)
    assert learn.references_payload({**timed, "sizes": refs["sizes"]})["sizes"] == refs["sizes"]


def test_the_readme_prose_states_no_measured_figure() -> None:
    """Outside the generated blocks, code and tables, every percentage in README.md and docs/ is a
    quote of the thesis (afford.thesis) or a setting of the code, and no time or speed-up is typed."""
    import re

    from afford import thesis
    from afford.bench.curve import TARGETS
    from afford.learning.diagnostics import BORDERLINE_BANDS

    def pct(v: float) -> str:
        return f"{100 * v:.1f}".rstrip("0").rstrip(".") + "%"

    allowed = {pct(thesis.ACCURACY), pct(thesis.MAX_SHARE), *map(pct, thesis.ECONOMY.values()),
               *map(pct, thesis.TABLE_6_3.values()), *map(pct, BORDERLINE_BANDS), *map(pct, TARGETS),
               pct(afford.World(afford.WorldSpec(robot=afford.RobotStart())).robot.success_fraction)}
    for path in [*docs.pages(ROOT), ROOT / "docs" / "index.md"]:
        text = re.sub(r"<!-- ([\w-]+):begin -->.*?<!-- \1:end -->", "", path.read_text(), flags=re.S)
        text = re.sub(r"```.*?```", "", text, flags=re.S)
        prose = "\n".join(line for line in text.splitlines() if not line.startswith("|"))
        percentages = set(re.findall(r"(?<![\w.])\d+(?:\.\d+)?%", prose))
        assert percentages <= allowed, f"{path.name}: typed percentages {sorted(percentages - allowed)}"
        timings = re.findall(r"\d+(?:\.\d+)? ?(?:ms|µs|s|min|trials/s)\b(?! ?substeps)|\d+(?:\.\d+)?× (?:the|faster)",
                             prose)
        assert not timings, f"{path.name}: typed timings {timings}"


def test_every_generated_block_matches_its_results() -> None:
    """afford docs --check: every generated block of the README and the user guide (the learning,
    perceptual-economy, scaling and headline tables, ...) is what its results generate, and each
    lives on one page, once."""

    assert docs.stale(ROOT / "README.md") == []
    lines = [line for p in docs.pages(ROOT) for line in p.read_text().splitlines()]
    for name in docs.BLOCKS:
        begin, end = docs.markers(name)
        assert lines.count(begin) == 1 and lines.count(end) == 1, name  # on one page, once


@pytest.mark.parametrize("old", ["afford.learning.runner", "afford.execution.runner", "afford.experiments.runner",
                                 "afford.reproduce", "afford.execution.evaluation_report",
                                 "afford.experiments.body_scaling", "afford.experiments.generalisation"])
def test_names_that_moved_to_the_reports_still_import_with_a_warning(old: str) -> None:
    """Reports moved out of the runners (afford.report); each moved public name (some renamed) is the same object
    from its old module for one more release, with a DeprecationWarning naming its new home, and a
    name that never was there is still an AttributeError."""
    import importlib
    import warnings

    module = importlib.import_module(old)
    moved = module._MOVED  # the names, or the old names and the new ones where they were renamed
    assert moved
    for name, new in (moved.items() if isinstance(moved, dict) else zip(moved, moved, strict=True)):
        with pytest.warns(DeprecationWarning, match=rf"{old}\.{name} has moved to afford\.report\.\w+\.{new};"):
            obj = getattr(module, name)
        home = importlib.import_module(str(obj.__module__)) if callable(obj) else None
        assert home is None or home.__name__.startswith("afford.report.") and getattr(home, new) is obj
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
            module.not_a_name  # noqa: B018


@pytest.mark.parametrize(("old", "new"), [
    ("afford.scan_files", "afford.perception.scan_files"), ("afford.range_images", "afford.perception.range_images"),
    ("afford.feature_layout", "afford.perception.feature_layout"), ("afford.figures", "afford.pictures.figures"),
    ("afford.topdown", "afford.pictures.topdown"), ("afford.viewer", "afford.pictures.viewer")])
def test_a_module_that_moved_is_its_new_home_under_its_old_name_with_a_warning(old: str, new: str) -> None:
    """Scanning and features have a Python home (afford.perception), pictures another
    (afford.pictures); the old top-level names are the same module objects for one release."""
    import importlib
    import subprocess
    import sys

    script = (f"import warnings\nwarnings.simplefilter('always')\nwith warnings.catch_warnings(record=True) as w:\n"
              f"    import {old} as old\nimport {new} as new\nassert old is new, (old, new)\n"
              f"assert any(issubclass(x.category, DeprecationWarning) and '{old} has moved to {new}' in str(x.message)"
              f" for x in w), [str(x.message) for x in w]\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert importlib.import_module(new).__name__ == new


def test_no_module_of_the_package_imports_itself_round_a_circle() -> None:
    """Every import of one afford module by another, at the top or inside a function (or under
    TYPE_CHECKING), taken as an edge: the graph has no cycle. The two circles of the issue (the
    classifier and ReliefF, the model and perception) and the ones splits could make are gone."""
    import ast

    root = Path(afford.__file__).resolve().parent.parent
    modules = {}
    for path in (root / "afford").rglob("*.py"):
        name = ".".join(path.relative_to(root).with_suffix("").parts).removesuffix(".__init__")
        modules[name] = path
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("afford"):
                graph[name].add(node.module)
                graph[name].update(f"{node.module}.{a.name}" for a in node.names
                                   if f"{node.module}.{a.name}" in modules)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names if a.name.startswith("afford"))
    # Depth-first search for a back edge: a module reached again while it is on the path.
    state: dict[str, int] = {}  # 1: on the path, 2: done
    circles: list[list[str]] = []

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for nxt in sorted(graph[name] & modules.keys()):
            if state.get(nxt) == 1:
                circles.append(path[path.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[name] = 2

    for name in sorted(modules):
        if name not in state:
            visit(name, [name])
    assert len(modules) > 80 and not circles, circles


#: A function longer than this (its docstring not counted) or with more parameters than
#: MAX_PARAMETERS (self, cls, *args and **kwargs not counted) says why in its docstring (for
#: __init__, its class's), in a sentence beginning "Why so long:" or "Why so many parameters:".
MAX_LINES, MAX_PARAMETERS = 80, 8


def _function_sizes() -> list[tuple[str, int, int, str]]:
    """Every function of the package: (where, lines, parameters, its docstring or its class's)."""
    import ast

    out = []
    for path in sorted((ROOT / "python" / "afford").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        classes = {id(f): c for c in ast.walk(tree) if isinstance(c, ast.ClassDef) for f in c.body}
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            a = node.args
            params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
            lines = node.end_lineno - node.lineno + 1  # type: ignore[operator]
            doc = ast.get_docstring(node) or ""
            if doc:
                first = node.body[0]
                lines -= first.end_lineno - first.lineno + 1  # type: ignore[operator]
            if node.name == "__init__" and id(node) in classes:
                doc += "\n" + (ast.get_docstring(classes[id(node)]) or "")
            out.append((f"{path.relative_to(ROOT)}:{node.lineno} {node.name}", lines, len(params), doc))
    return out


def test_no_function_is_longer_or_wider_than_the_limits_without_saying_why() -> None:
    sizes = _function_sizes()
    assert len(sizes) > 500  # every module was read
    long = [f"{w} ({n} lines)" for w, n, _, doc in sizes if n > MAX_LINES and "Why so long:" not in doc]
    wide = [f"{w} ({p} parameters)" for w, _, p, doc in sizes
            if p > MAX_PARAMETERS and "Why so many parameters:" not in doc]
    assert not long and not wide, "\n".join(long + wide)
    # The reasons given are few: a limit that every function escapes limits nothing.
    excused = [w for w, n, p, doc in sizes if n > MAX_LINES or p > MAX_PARAMETERS]
    assert len(excused) <= 10, excused


def test_no_module_of_the_package_is_over_450_lines() -> None:
    modules = sorted((ROOT / "python" / "afford").rglob("*.py"))
    assert len(modules) > 80
    long = [f"{p.relative_to(ROOT)} ({n} lines)" for p in modules
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 450]
    assert not long, long
