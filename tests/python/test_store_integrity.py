"""The exploration store's integrity: every kind of damage is named when read, reported by verify
and mended by repair into arrays equal to a never-damaged run's; torn commit lines, extension to
more trials, bounded sizes and schema-1 stores (issue 17's reproductions 1-3)."""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from afford.cli import main
from afford.exploration import EnvironmentConfig, Repository, StoreDamageError, TrialConfig, run_trials
from afford.exploration.repository import COMMIT_LOG, MAX_TRIALS

CONFIG = TrialConfig(environment=EnvironmentConfig.simple(), behaviours=("move-forward", "turn-left"))


def _run(path: Path, n: int, repair: bool = False) -> None:
    # In this process (a thread runs the trials: a pool of processes gives the same data, as
    # test_exploration checks, and costs a start-up per run).
    with ThreadPoolExecutor(1) as executor:
        run_trials(CONFIG, n, seed=4, out=path, executor=executor, chunk=4, progress=False, repair=repair)


def _values(path: Path) -> dict[str, np.ndarray]:
    """Every array's committed rows, unchecked (so that damage would show as a difference)."""
    repo = Repository.open(path)
    idx = repo.committed()
    return {name: np.asarray(repo.array(name)[:])[idx] for name in repo.array_names()}


def _same_as(path: Path, clean: Path) -> None:
    a, b = _values(clean), _values(path)
    assert set(a) == set(b)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    # The same commit records (the log is rewritten in chunk order, then appended to).
    assert sorted((path / COMMIT_LOG).read_text().splitlines()) == sorted((clean / COMMIT_LOG).read_text().splitlines())


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("clean") / "s.zarr"
    _run(path, 12)
    return path


def _flip(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _lines(store: Path) -> list[str]:
    return (store / COMMIT_LOG).read_text().splitlines(keepends=True)


def _damages(clean: Path) -> dict[str, tuple[Callable[[Path], None], str]]:
    """Each kind of damage, and what the error must name."""
    repo = Repository.open(clean)
    out: dict[str, tuple[Callable[[Path], None], str]] = {
        "deleted features chunk": (lambda s: (s / "features" / "c" / "1" / "0").unlink(),
                                   r"array 'features', chunk 1 \(trials 4 \.\. 7, file features/c/1/0, missing\)"),
        "negative commit line": (lambda s: (s / COMMIT_LOG).write_text("-1\n" + "".join(_lines(s))),
                                 r"commits.log: line 1: expected a record of chunk, rows and sums, got '-1'"),
        "duplicate commit line": (lambda s: (s / COMMIT_LOG).write_text("".join(_lines(s) + _lines(s)[:1])),
                                  r"commits.log: line 4: chunk \d is committed again \(first on line 1\)"),
        "commit of another chunk's rows": (
            lambda s: (s / COMMIT_LOG).write_text("".join([_lines(s)[0].replace('"rows":[', '"rows":[1')]
                                                          + _lines(s)[1:])),
            r"commits.log: line 1: chunk \d holds rows"),
        "non-UTF-8 commit line": (
            lambda s: (s / COMMIT_LOG).write_bytes(b"\xff\xfe\n" + (s / COMMIT_LOG).read_bytes()),
            r"commits.log: line 1: not UTF-8"),
    }
    success = next(c for c in range(3) if repo.chunk_file("success", c).is_file())
    out["deleted success chunk"] = (lambda s: (s / "success" / "c" / str(success) / "0").unlink(),
                                    rf"array 'success', chunk {success} .*, missing\)")
    out["truncated features chunk"] = (
        lambda s: (s / "features/c/2/0").write_bytes((s / "features/c/2/0").read_bytes()[:100]),
        r"array 'features', chunk 2 \(trials 8 \.\. 11, file features/c/2/0\) cannot be decoded")
    # A chunk file that is no regular file: read until memory ran out (/dev/zero), hung (a FIFO).
    def replaced(kind: str) -> Callable[[Path], None]:
        def damage(s: Path) -> None:
            import os

            f = s / "features" / "c" / "1" / "0"
            f.unlink()
            if kind == "symlink":
                f.symlink_to("/dev/zero")
            elif kind == "fifo":
                os.mkfifo(f)
            else:
                f.mkdir()
        return damage

    for kind, called in (("symlink", "a symbolic link"), ("fifo", "a FIFO"), ("folder", "a directory")):
        out[f"features chunk replaced by a {kind}"] = (
            replaced(kind), rf"array 'features', chunk 1 \(trials 4 \.\. 7, file features/c/1/0\) is {called}, "
                            "not a regular file")
    for name in repo.array_names():  # a flipped byte in one chunk of every array there is a file of
        chunk = next(c for c in range(3) if repo.chunk_file(name, c).is_file())
        rel = repo.chunk_file(name, chunk).relative_to(clean)
        out[f"flipped byte in {name}"] = (lambda s, rel=rel: _flip(s / rel),
                                          rf"array '{name}', chunk {chunk} .*file {rel}")
    return out


def test_every_kind_of_damage_is_named_reported_and_repaired(clean: Path, tmp_path: Path,
                                                             report: list[str]) -> None:
    damages = _damages(clean)
    assert len([k for k in damages if k.startswith("flipped")]) >= 8
    for kind, (damage, named) in damages.items():
        store = tmp_path / kind.replace(" ", "_")
        shutil.copytree(clean, store)
        damage(store)
        # Reading names it...
        with pytest.raises(StoreDamageError, match=named):
            repo = Repository.open(store)
            repo.datasets()
            for name in repo.array_names():
                repo.read(name)
        # ... verify reports it, and a run of the same arguments refuses the store ...
        found = Repository.open(store).verify()
        assert not found.sound and any(re.search(named, p) for p in found.problems), (kind, found)
        with pytest.raises(StoreDamageError, match="rerun with --repair"):
            _run(store, 12)
        # ... and repair computes the damaged chunks again, as a clean run made them.
        _run(store, 12, repair=True)
        assert Repository.open(store).verify().sound, kind
        _same_as(store, clean)
    report.append(f"store damage: {len(damages)} kinds ({', '.join(damages)}) each named on reading, reported by "
                  "verify, refused by explore and repaired into arrays equal to a clean run's")


def test_a_torn_last_commit_line_is_no_commit_and_is_cut_off_on_resume(clean: Path, tmp_path: Path) -> None:
    # Issue 17's first reproduction: the next commit used to be appended to the fragment.
    store = tmp_path / "torn.zarr"
    shutil.copytree(clean, store)
    lines = _lines(store)
    (store / COMMIT_LOG).write_text("".join(lines[:2]) + lines[2][:40])
    repo = Repository.open(store)
    assert repo.committed_chunks() == {json.loads(line)["chunk"] for line in lines[:2]}
    found = repo.verify()
    assert found.sound and found.torn and found.committed == 2
    _run(store, 12)
    assert not Repository.open(store).verify().torn
    _same_as(store, clean)


def test_verify_command_says_sound_or_lists_the_damage(clean: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["verify", str(clean), "--quiet"]) == 0
    assert capsys.readouterr().out.strip().endswith("sound: 3 committed chunks of 3 (12 trials), 13 arrays, "
                                                    "every digest matches")
    store = tmp_path / "d.zarr"
    shutil.copytree(clean, store)
    (store / "features" / "c" / "2" / "0").unlink()
    assert main(["verify", str(store), "--quiet", "--json", str(tmp_path / "v.json")]) == 1
    out = capsys.readouterr().out.splitlines()
    assert "chunk 2 (trials 8 .. 11, file features/c/2/0, missing)" in out[0] and "1 problem;" in out[-1]
    assert json.loads((tmp_path / "v.json").read_text())["sound"] is False
    # afford learn refuses it in one line, naming the chunk.
    assert main(["learn", str(store), "--out", str(tmp_path / "m"), "--quiet", "--no-mirror"]) == 2
    assert "array 'features', chunk 2" in capsys.readouterr().err


def test_extending_a_store_equals_a_store_made_at_the_larger_size(clean: Path, tmp_path: Path) -> None:
    small = tmp_path / "small.zarr"
    _run(small, 6)  # its last chunk holds 2 of 4 rows: it is computed again, whole
    _run(small, 12)
    assert Repository.open(small).n_trials == 12
    _same_as(small, clean)
    with pytest.raises(ValueError, match="holds a run of 12 trials, more than the 8 asked for"):
        _run(small, 8)


def test_sizes_are_bounded_before_anything_is_allocated(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # Issue 17's third reproduction: 1e20 trials grew without bound and left a store behind.
    out = tmp_path / "huge.zarr"
    assert main(["explore", "--env", "simple", "--trials", "99999999999999999999", "--out", str(out), "--quiet"]) == 2
    assert f"the number of trials must be 1 .. {MAX_TRIALS:,}" in capsys.readouterr().err and not out.exists()
    with pytest.raises(ValueError, match="the chunk size must be 1 .. 1,024"):
        run_trials(CONFIG, 10, out=out, chunk=10**6, progress=False)
    assert not out.exists()


def test_a_schema_1_store_is_read_without_digests_and_not_written(clean: Path, tmp_path: Path) -> None:
    import zarr

    old = tmp_path / "v1.zarr"
    shutil.copytree(clean, old)
    zarr.open_group(str(old), mode="r+").attrs["schema_version"] = 1
    (old / COMMIT_LOG).write_text("".join(f"{json.loads(line)['chunk']}\n" for line in _lines(clean)))
    repo = Repository.open(old)
    X, y = repo.dataset("move-forward")
    np.testing.assert_array_equal(X, Repository.open(clean).dataset("move-forward")[0])
    found = repo.verify()
    assert found.sound and not found.digests
    with pytest.raises(ValueError, match="older afford .* can be read, not written"):
        _run(old, 12)
    (old / COMMIT_LOG).write_text("0\n-1\n")
    with pytest.raises(StoreDamageError, match="line 2: expected a chunk index, got '-1'"):
        Repository.open(old).committed()


def test_a_schema_version_that_is_no_integer_is_named_as_such(clean: Path, tmp_path: Path) -> None:
    """A string '2' used to read "has schema version '2'; this afford reads versions 1 and 2"."""
    import zarr

    odd = tmp_path / "odd.zarr"
    shutil.copytree(clean, odd)
    for value, shown in (("2", "the str '2'"), (2.0, "the float 2.0"), (True, "the bool True"), (7, "7")):
        zarr.open_group(str(odd), mode="r+").attrs["schema_version"] = value
        with pytest.raises(ValueError, match=f"zarr.json: schema_version is {shown}; this afford reads the integers "
                                             "1 and 2"):
            Repository.open(odd)


def test_an_array_without_its_metadata_is_named_and_nothing_is_discarded(clean: Path, tmp_path: Path,
                                                                          capsys) -> None:  # type: ignore[no-untyped-def]
    """success/zarr.json deleted used to make verify blame every commit line, and --repair emptied
    commits.log (the trials lost for good) and ended in the bare "error: success"."""
    from afford.cli import main

    for name in ("success", "blocking_contact"):
        damaged = tmp_path / f"{name}.zarr"
        shutil.copytree(clean, damaged)
        (damaged / name / "zarr.json").unlink()
        log = (damaged / COMMIT_LOG).read_bytes()
        assert main(["verify", str(damaged)]) == 2
        err = capsys.readouterr().err
        assert f"{name}/zarr.json is missing" in err and "restore the file" in err and len(err.splitlines()) == 1
        with pytest.raises(StoreDamageError, match=f"{name}/zarr.json is missing"):
            _run(damaged, 12, repair=True)
        assert (damaged / COMMIT_LOG).read_bytes() == log  # nothing discarded
        shutil.copy(clean / name / "zarr.json", damaged / name / "zarr.json")  # restored: whole again
        assert Repository.open(damaged).verify().sound


def test_provenance_is_covered_by_its_digest(clean: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Reordering the behaviours attribute used to pass verify, and dataset("turn-left") returned
    turn-right's labels; a robot of "x" was checked nowhere."""
    import zarr

    from afford.cli import main

    edits = {"behaviours": lambda v: v[::-1], "robot": lambda v: "x", "run_seed": lambda v: v + 1,
             "scanner": lambda v: {**v, "max_range": 80.0}}
    for key, edit in edits.items():
        tampered = tmp_path / f"{key}.zarr"
        shutil.copytree(clean, tampered)
        group = zarr.open_group(str(tampered), mode="r+")
        group.attrs[key] = edit(group.attrs[key])
        with pytest.raises(StoreDamageError, match="provenance .* differs from its digest"):
            Repository.open(tampered)
        assert main(["verify", str(tampered)]) == 2
        err = capsys.readouterr().err
        assert "differs from its digest" in err and len(err.strip().splitlines()) == 1
    # n_trials is not provenance: extending a store changes it, and the digest still holds.
    _run(tmp_path / "grown.zarr", 8)
    _run(tmp_path / "grown.zarr", 12)
    assert Repository.open(tmp_path / "grown.zarr").verify().sound
