"""Sharded synthesis (``shards=K`` through hydra's launcher) and ``snapfit merge``.

The sharded runs go through the real CLI: the default launcher (jobs one after another in
the process) and ``hydra/launcher=submitit_local`` (hydra-submitit-launcher's code path:
each job a separate process started by submitit, its result pickled back).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from snapcli import run_snapfit
from snapfit.dataset import merge as merge_mod
from snapfit.dataset import open_dataset, validate, write_dataset
from snapfit.dataset.merge import merge
from snapfit.errors import SnapfitError
from trialgen import channels, fixture_trials

TINY = ["preset=tiny", "n_trials=6", "progress=false"]


def _same_trials(a: Path, b: Path) -> None:
    """Trial for trial: ids, every metadata column but where it is stored, every sample."""
    da, db = open_dataset(a), open_dataset(b)
    where = ["file", "row_start", "row_stop"]
    ta, tb = da.trials.drop(columns=where), db.trials.drop(columns=where)
    assert ta.trial_id.tolist() == tb.trial_id.tolist()
    assert ta.equals(tb)
    for tid in ta.trial_id.tolist():
        assert da.read_trial(int(tid)).equals(db.read_trial(int(tid))), tid


def _inodes(root: Path) -> dict[str, tuple[int, str]]:
    info = json.loads((root / "meta" / "info.json").read_text())
    return {
        rel: ((root / rel).stat().st_ino, e["sha256"])
        for rel, e in info["files"].items()
        if rel.startswith("data/")
    }


def test_sharded_synth_equals_unsharded_local_and_submitit(tmp_path: Path):
    r = run_snapfit("synth", *TINY, f"out={tmp_path / 'one'}", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    r = run_snapfit("synth", *TINY, "shards=3", f"out={tmp_path / 'local'}", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "from 3 shards" in r.stdout and "BasicLauncher" in r.stdout
    r = run_snapfit(
        "synth",
        *TINY,
        "shards=3",
        "keep_work=true",  # keeps submitit's job folders to look at
        f"out={tmp_path / 'sub'}",
        "hydra/launcher=submitit_local",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "LocalLauncher" in r.stdout

    for out in ("local", "sub"):
        info = validate(tmp_path / out)
        assert info["counts"]["trials"] == 6
        _same_trials(tmp_path / "one", tmp_path / out)  # splits too: drawn over all trials
        write = info["provenance"]["writes"][-1]
        assert write["generator"] == "snapfit synth" and write["shards"]["count"] == 3
        assert [s["trial_ids"] for s in write["sources"]] == [[0, 1], [2, 3], [4, 5]]
        assert write["config"]["n_trials"] == 6 and write["config"]["first_trial"] == 0
    assert not (tmp_path / ".local.shards").exists()  # the stage is gone after success
    # submitit ran each job in its own process: one folder per job, its pickled result,
    # and the job's own output naming the shard it wrote
    stage = next((tmp_path / ".sub.shards").iterdir())
    folders = [f for f in (stage / "jobs" / ".submitit").iterdir() if f.name.isdigit()]
    assert len(folders) == 3  # submitit_local's job ids are the jobs' process ids
    assert all(list(f.glob("*_result.pkl")) for f in folders)
    logs = " ".join(p.read_text() for p in stage.glob("jobs/.submitit/*/*_log.out"))
    assert all(f"shard-00{k}" in logs for k in range(3))
    assert not list(stage.glob("shard-*"))  # shard datasets used up by the merge


def test_merge_moves_files_and_link_keeps_sources(tmp_path: Path):
    a, b = tmp_path / "a", tmp_path / "b"
    write_dataset(a, fixture_trials(7), channels(), trials_per_file=3)
    write_dataset(b, fixture_trials(4, start=20), channels(), trials_per_file=3)
    ref = tmp_path / "ref"
    write_dataset(ref, fixture_trials(7) + fixture_trials(4, start=20), channels())
    before = {**_inodes(a), **{f"b/{k}": v for k, v in _inodes(b).items()}}

    linked = merge([b, a], tmp_path / "linked", mode="link")
    assert validate(a) and validate(b)  # hard links: the sources stay valid
    moved_info = merge([a, b], tmp_path / "moved")  # order does not matter: by trial id
    assert not a.exists() and not b.exists()  # used up (nothing else was in them)
    for out, info in ((tmp_path / "linked", linked), (tmp_path / "moved", moved_info)):
        assert validate(out)["counts"] == info["counts"]
        _same_trials(ref, out)
        after = _inodes(out)
        assert len(after) == 5
        # the very files (inodes) with their checksums: moved, not re-encoded
        assert sorted(after.values()) == sorted(before.values())
    write = moved_info["provenance"]["writes"][-1]
    assert write["generator"] == "snapfit merge" and write["merge"]["mode"] == "move"
    assert [s["path"] for s in write["sources"]] == [str(a), str(b)]


def test_merge_killed_part_way_is_undone_by_the_next(tmp_path: Path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    write_dataset(a, fixture_trials(4), channels(), trials_per_file=2)
    write_dataset(b, fixture_trials(3, start=10), channels(), trials_per_file=2)

    def boom(*args, **kw):
        raise RuntimeError("disk full")

    monkeypatch.setattr(merge_mod, "write_meta", boom)
    with pytest.raises(RuntimeError):
        merge([a, b], tmp_path / "m")
    assert validate(a) and validate(b)  # an error moves everything back at once
    assert not (tmp_path / "m").exists() and not (tmp_path / ".m.merging").exists()

    monkeypatch.setattr(merge_mod, "_abort", lambda *a: None)  # as if killed: no cleanup
    with pytest.raises(RuntimeError):
        merge([a, b], tmp_path / "m")
    assert (tmp_path / ".m.merging" / ".snapfit-merge.json").is_file()
    assert not list(a.glob("data/**/*.parquet"))  # the files sit in the temp dir
    monkeypatch.undo()
    info = merge([a, b], tmp_path / "m")  # undoes the killed merge, then merges
    assert info["counts"]["trials"] == 7 and validate(tmp_path / "m")
    assert not (tmp_path / ".m.merging").exists()


@pytest.fixture
def sources(tmp_path: Path) -> dict[str, Path]:
    d = {name: tmp_path / name for name in ("a", "b", "overlap", "other_channels")}
    write_dataset(d["a"], fixture_trials(3), channels())
    write_dataset(d["b"], fixture_trials(3, start=10), channels())
    write_dataset(d["overlap"], fixture_trials(2, start=2), channels())
    write_dataset(d["other_channels"], fixture_trials(2, start=30), channels()[:-1])
    d["not_a_dataset"] = tmp_path / "notes"
    d["not_a_dataset"].mkdir()
    (d["not_a_dataset"] / "readme.txt").write_text("hello")
    return d


@pytest.mark.parametrize(
    ("extra", "out", "expected"),
    [
        ("not_a_dataset", "m", "notes/meta/info.json: missing (not a snapfit dataset"),
        ("other_channels", "m", "other_channels: its channel table differs from that of"),
        ("overlap", "m", "overlap: trial ids overlap: trial 2 is in"),
        ("b", "b", "b: already exists; merge writes a new dataset"),
    ],
)
def test_merge_bad_input_is_one_line_and_touches_nothing(
    tmp_path: Path, sources, extra, out, expected
):
    before = {k: _inodes(p) for k, p in sources.items() if k != "not_a_dataset"}
    r = run_snapfit(
        "merge", f"out={tmp_path / out}", f"sources=[{sources['a']},{sources[extra]}]", cwd=tmp_path
    )
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert expected in r.stderr and str(tmp_path) in r.stderr
    assert not (tmp_path / "m").exists() and not (tmp_path / ".m.merging").exists()
    for k, inodes in before.items():  # every source as it was
        assert _inodes(sources[k]) == inodes and validate(sources[k])


def test_merge_api_refuses_a_source_on_another_filesystem(tmp_path: Path, monkeypatch, sources):
    real = Path.stat

    def stat(self, *a, **kw):
        st = real(self, *a, **kw)
        if self == sources["b"]:
            return os.stat_result((*st[:2], st.st_dev + 1, *st[3:]))
        return st

    monkeypatch.setattr(Path, "stat", stat)
    with pytest.raises(SnapfitError, match="another filesystem"):
        merge([sources["a"], sources["b"]], tmp_path / "m")
    monkeypatch.undo()
    assert validate(sources["a"]) and validate(sources["b"])


FAIL_SHARD_1 = """
import sys
import snapfit.synth.app as app
from snapfit.errors import SnapfitError

real = app.synthesize

def synthesize(cfg, out):
    if int(cfg.first_trial) == 2:
        raise SnapfitError("simulated failure")
    return real(cfg, out)

app.synthesize = synthesize
from snapfit.cli import main
main(sys.argv[1:])
"""


def test_failed_shard_is_one_line_and_a_rerun_resumes(tmp_path: Path):
    args = ["synth", "preset=tiny", "n_trials=4", "shards=2", "progress=false"]
    out = tmp_path / "ds"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run(
        [sys.executable, "-c", FAIL_SHARD_1, *args, f"out={out}"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines()[-1] == (
        "snapfit: shard 1 (trials 2..3) failed: simulated failure; rerun the same command to resume"
    )
    assert not out.exists()
    done = list((tmp_path / ".ds.shards").glob("*/shard-000/meta/info.json"))
    assert len(done) == 1  # shard 0 finished and is kept for the rerun
    r = run_snapfit(*args, f"out={out}", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "from 2 shards (1 run now" in r.stdout
    assert validate(out)["counts"]["trials"] == 4
