"""Bad input through the real CLI (issue 13): exit 2, one line on stderr, no
traceback, and every file that existed before is byte-identical afterwards.

One tiny dataset (and one checkpoint) per module; each case works on its own
copy, so a case that damages its input cannot leak into the next one.
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from functools import cached_property
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from snapcli import TINY_TRAIN
from snapfit.dataset import validate, write_dataset
from trialgen import channels, fixture_trials

SNAPFIT = str(Path(sys.executable).parent / "snapfit")
FIRST = "data/chunk-000/file-000.parquet"
TRAIN_FAST = [*TINY_TRAIN, "train.epochs=1"]


# -- shared inputs ------------------------------------------------------------------------


class World:
    """The module's inputs; the checkpoint and the MCAP recording are made on first use."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.good = root / "good"  # a valid 24-trial dataset; cases copy it before damaging it
        write_dataset(self.good, fixture_trials(24), channels(), trials_per_file=8)
        self.csv = _csv(root / "ok.csv")
        self.cache = root / "cache"

    def copy(self, name: str) -> Path:
        dst = self.root / "cases" / name
        shutil.copytree(self.good, dst, symlinks=True)
        return dst

    @cached_property
    def checkpoint(self) -> Path:
        from snapfit.models.train import run

        cfg = {
            "dataset": str(self.good),
            "model": {"name": "snapnet_no_gru", "d_c": 8, "d_att": 8, "head": 8},
            "protocol": {"window": 24, "transient_s": 0.12, "pre_s": 0.02},
            "train": {"epochs": 1, "progress": False},
        }
        run(cfg, self.root / "run")
        return self.root / "run" / "checkpoint"

    @cached_property
    def mcap(self) -> Path:
        sys.path.insert(0, str(Path(__file__).parent / "ingest"))
        from ingest_recording import write_recording

        return write_recording(self.root / "rec.mcap")


def _csv(path: Path, n: int = 200) -> Path:
    t = np.arange(n) / 100.0
    rows = ["t,joint_vel_0,load_axial"] + [
        f"{t[i]:.3f},{0.01 * np.sin(i / 5):.5f},{np.cos(i / 7):.5f}" for i in range(n)
    ]
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory) -> World:
    return World(tmp_path_factory.mktemp("bad"))


def snapshot(*paths: Path) -> dict[str, str]:
    """Every file (content hash) and symlink (target) under ``paths``."""
    out: dict[str, str] = {}
    for top in paths:
        items = [top] if not top.is_dir() or top.is_symlink() else sorted(top.rglob("*"))
        for p in items:
            if p.is_symlink():
                out[str(p)] = "->" + os.readlink(p)
            elif p.is_file():
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def cli(
    *args: str, world: World, preexec: Callable[[], None] | None = None, timeout: float = 120
) -> subprocess.CompletedProcess:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "SNAPFIT_CACHE": str(world.cache)}
    return subprocess.run(
        [SNAPFIT, *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=world.root,
        preexec_fn=preexec,
        timeout=timeout,
    )


def assert_one_line(r: subprocess.CompletedProcess, *words: str) -> str:
    err = r.stderr.strip()
    assert r.returncode == 2, (r.returncode, r.stdout[-2000:], err[-3000:])
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for w in words:
        assert w in err, err
    return err


# -- the cases: (args, paths that must stay byte-identical, words the message names) ------


def _user_folder(w: World, name: str) -> Path:
    d = w.root / "cases" / name
    for rel, text in (
        ("data/raw/experiment.csv", "t,x\n0,1\n"),
        ("data/NOTES.md", "notes\n"),
        ("data/extra/calib.json", "{}\n"),
    ):
        (d / rel).parent.mkdir(parents=True, exist_ok=True)
        (d / rel).write_text(text)
    return d


def _lost_meta(w: World, name: str) -> Path:
    d = w.copy(name)
    (d / "meta").unlink()
    for m in d.glob(".meta-*"):
        shutil.rmtree(m)
    return d


def _nan_injected(w: World, name: str) -> Path:
    d = w.copy(name)
    t = pq.read_table(d / FIRST)
    col = t.column("load_axial").to_numpy().copy()
    col[10] = np.nan
    t = t.set_column(t.schema.get_field_index("load_axial"), "load_axial", [col.astype("f4")])
    pq.write_table(t, d / FIRST, compression="zstd")
    return d


def _flipped(w: World, name: str) -> Path:
    """Same size, one byte changed mid-file: only the sha256 can tell."""
    d = w.copy(name)
    p = d / FIRST
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0xFF
    p.write_bytes(bytes(b))
    return d


def _truncated(w: World, name: str) -> Path:
    d = w.copy(name)
    p = d / FIRST
    p.write_bytes(p.read_bytes()[:100])
    return d


def _no_channels(w: World, name: str) -> Path:
    d = w.copy(name)
    info_path = (d / "meta").resolve() / "info.json"
    info = json.loads(info_path.read_text())
    del info["channels"]
    info_path.write_text(json.dumps(info))
    return d


def _a_file(w: World, name: str) -> Path:
    p = w.root / "cases" / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text("not a directory\n")
    return p


def _loop(w: World, name: str) -> Path:
    a, b = w.root / "cases" / f"{name}-a", w.root / "cases" / f"{name}-b"
    a.parent.mkdir(parents=True, exist_ok=True)
    a.symlink_to(b)
    b.symlink_to(a)
    return a


def _csv_with(w: World, name: str, line: int, text: str) -> Path:
    p = w.root / "cases" / f"{name}.csv"
    p.parent.mkdir(parents=True, exist_ok=True)
    lines = w.csv.read_text().splitlines()
    lines[line - 1] = text
    p.write_text("\n".join(lines) + "\n")
    return p


UNWRITABLE = "/sys/snapfit-test-unwritable"  # even root cannot create files in sysfs

Case = Callable[[World, str], tuple[list[str], list[Path], list[str]]]
CASES: dict[str, Case] = {}


def case(fn: Case) -> Case:
    CASES[fn.__name__] = fn
    return fn


@case
def synth_into_user_folder(w, n):
    d = _user_folder(w, n)
    return ["synth", "preset=tiny", "n_trials=1", f"out={d}"], [d], ["not empty"]


@case
def synth_over_dataset_without_meta(w, n):
    d = _lost_meta(w, n)
    return ["synth", "preset=tiny", "n_trials=1", f"out={d}"], [d], ["not a snapfit dataset"]


@case
def ingest_over_dangling_meta(w, n):
    d = w.copy(n)
    for m in d.glob(".meta-*"):
        shutil.rmtree(m)  # `meta` now points nowhere; the data files are still there
    return ["ingest", f"csv={w.csv}", f"out={d}"], [d], ["not a snapfit dataset"]


@case
def ingest_into_user_folder(w, n):
    d = _user_folder(w, n)
    return ["ingest", f"csv={w.csv}", f"out={d}"], [d], ["not empty"]


@case
def validate_unlisted_parquet(w, n):
    d = w.copy(n)
    shutil.copy(d / FIRST, d / "data/chunk-000/copy.parquet")
    return ["validate", f"dataset={d}"], [d], ["copy.parquet"]


@case
def append_over_unlisted_parquet(w, n):
    d = w.copy(n)
    shutil.copy(d / FIRST, d / "data/stray.parquet")
    return ["ingest", f"csv={w.csv}", f"out={d}"], [d], ["stray.parquet"]


@case
def train_on_nan_dataset(w, n):
    d = _nan_injected(w, n)
    return (
        ["train", f"dataset={d}", f"out={w.root / 'cases' / (n + '-out')}", *TRAIN_FAST],
        [d],
        [FIRST],
    )


@case
def eval_on_corrupt_dataset(w, n):
    d = _flipped(w, n)
    return ["eval", f"checkpoint={w.checkpoint}", f"dataset={d}"], [d, w.checkpoint], ["sha256"]


@case
def bench_on_corrupt_dataset(w, n):
    d = _flipped(w, n)
    out = w.root / "cases" / f"{n}-sweep"
    args = ["bench", "-m", f"dataset={d}", f"hydra.sweep.dir={out}", *TRAIN_FAST]
    return args, [d], ["sha256"]


@case
def ingest_joint_names_match_nothing(w, n):
    out = w.root / "cases" / n
    names = "[panda_joint1,panda_joint2,panda_joint3]"
    args = ["ingest", f"mcap={w.mcap}", f"out={out}", f"mapping.streams.joints.joint_names={names}"]
    return args, [w.mcap], ["joints", "panda_joint1", "fr3_joint1"]


@case
def csv_non_numeric_cell(w, n):
    p = _csv_with(w, n, 42, "0.400,abc,1.0")
    return ["ingest", f"csv={p}", f"out={w.root / 'cases' / n}"], [p], ["line 42", "joint_vel_0"]


@case
def csv_time_backwards(w, n):
    p = _csv_with(w, n, 42, "0.100,0.0,1.0")
    return ["ingest", f"csv={p}", f"out={w.root / 'cases' / n}"], [p], ["line 42", "'t'"]


@case
def info_without_channels(w, n):
    d = _no_channels(w, n)
    return ["info", f"dataset={d}"], [d], ["channels"]


@case
def viz_without_channels(w, n):
    d = _no_channels(w, n)
    return (
        ["viz", f"dataset={d}", "trial=1", f"out={w.root / 'cases' / (n + '.rrd')}"],
        [d],
        ["channels"],
    )


@case
def train_undecodable_parquet(w, n):
    d = _truncated(w, n)
    return (
        ["train", f"dataset={d}", f"out={w.root / 'cases' / (n + '-out')}", *TRAIN_FAST],
        [d],
        [FIRST],
    )


@case
def viz_undecodable_parquet(w, n):
    d = _truncated(w, n)
    return (
        ["viz", f"dataset={d}", "trial=1", f"out={w.root / 'cases' / (n + '.rrd')}"],
        [d],
        [FIRST],
    )


@case
def export_undecodable_parquet(w, n):
    d = _truncated(w, n)
    return (
        ["export", f"dataset={d}", "trial=1", f"out={w.root / 'cases' / (n + '.mcap')}"],
        [d],
        [FIRST],
    )


@case
def train_out_is_a_file(w, n):
    f = _a_file(w, n)
    return ["train", f"dataset={w.good}", f"out={f}", *TRAIN_FAST], [f, w.good], ["is a file"]


@case
def train_out_unwritable(w, n):
    return (
        ["train", f"dataset={w.good}", f"out={UNWRITABLE}", *TRAIN_FAST],
        [w.good],
        ["not writable"],
    )


@case
def synth_out_is_a_file(w, n):
    f = _a_file(w, n)
    return ["synth", "preset=tiny", "n_trials=1", f"out={f}"], [f], ["is a file"]


@case
def synth_out_unwritable(w, n):
    return ["synth", "preset=tiny", "n_trials=1", f"out={UNWRITABLE}"], [], ["not writable"]


@case
def synth_out_symlink_loop(w, n):
    a = _loop(w, n)
    return ["synth", "preset=tiny", "n_trials=1", f"out={a}"], [], ["symlink loop"]


@case
def viz_out_under_a_file(w, n):
    f = _a_file(w, n)
    return ["viz", f"dataset={w.good}", "trial=1", f"out={f}/x.rrd"], [f, w.good], ["file"]


@case
def viz_out_unwritable(w, n):
    return (
        ["viz", f"dataset={w.good}", "trial=1", f"out={UNWRITABLE}.rrd"],
        [w.good],
        ["not writable"],
    )


@case
def export_out_under_a_file(w, n):
    f = _a_file(w, n)
    return ["export", f"dataset={w.good}", "trial=1", f"out={f}/x.mcap"], [f, w.good], ["file"]


@case
def export_out_unwritable(w, n):
    return (
        ["export", f"dataset={w.good}", "trial=1", f"out={UNWRITABLE}.mcap"],
        [w.good],
        ["not writable"],
    )


@case
def closedloop_out_is_a_file(w, n):
    f = _a_file(w, n)
    return ["closedloop", "trials=1", f"out={f}"], [f], ["is a file"]


@case
def closedloop_out_unwritable(w, n):
    return ["closedloop", "trials=1", f"out={UNWRITABLE}"], [], ["not writable"]


@case
def publish_path_name(w, n):
    out = w.root / "cases" / n
    return (
        ["publish", f"dataset={w.good}", f"out={out}", "name=../../evil"],
        [w.good],
        ["../../evil"],
    )


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input(world: World, name: str) -> None:
    args, keep, words = CASES[name](world, name)
    before = snapshot(*keep)
    assert_one_line(cli(*args, world=world), *words)
    assert snapshot(*keep) == before


# -- the typed-config cases (structured configs, issue 20) -------------------------------------

CONFIG_CASES = {
    "synth_n_trials_abc": ["synth", "preset=tiny", "n_trials=abc"],
    "synth_speeds_fast": ["synth", "preset=tiny", "n_trials=1", "speeds_mm_s=fast"],
    "synth_hard_negative_frac": ["synth", "preset=tiny", "n_trials=1", "hard_negative_frac=2.5"],
    "synth_misspelled_key": ["synth", "preset=tiny", "n_trials=1", "+n_trails=3"],
    "train_epochs_abc": ["train", *TRAIN_FAST, "train.epochs=abc"],
    "train_epochs_negative": ["train", *TRAIN_FAST, "train.epochs=-3"],
    "train_d_h_big": ["train", *TRAIN_FAST, "model=snapnet", "model.d_h=big"],
    "eval_subset_bogus": ["eval", "subset=bogus"],
    "closedloop_trials_abc": ["closedloop", "trials=abc"],
    "closedloop_misalignment_negative": ["closedloop", "trials=1", "misalignment_mm=-3"],
}


@pytest.mark.parametrize("name", sorted(CONFIG_CASES))
def test_bad_config_value(world: World, name: str) -> None:
    args = list(CONFIG_CASES[name])
    out = world.root / "cases" / name
    if args[0] == "synth":
        args.append(f"out={out}")
    elif args[0] == "train":
        args[1:1] = [f"dataset={world.good}", f"out={out}"]
    elif args[0] == "eval":
        args[1:1] = [f"checkpoint={world.checkpoint}", f"dataset={world.good}"]
    else:
        args.append(f"out={out}")
    before = snapshot(world.good)
    # refused at compose time; bounded in case a regression lets one run
    assert_one_line(cli(*args, world=world, timeout=20))
    assert snapshot(world.good) == before
    assert not out.exists() or not any(out.iterdir())


# -- data kept: appends and label edits leave a user's files under data/ alone -------------


def test_append_and_label_apply_keep_user_files(world: World) -> None:
    d = world.root / "cases" / "user-files"
    r = cli("ingest", f"csv={world.csv}", f"out={d}", world=world)
    assert r.returncode == 0, r.stderr
    _user_folder(world, "user-files")
    user = snapshot(d / "data/raw", d / "data/NOTES.md", d / "data/extra")
    r = cli("ingest", f"csv={world.csv}", f"out={d}", world=world)  # an append
    assert r.returncode == 0, r.stderr
    labels = world.root / "labels.csv"
    labels.write_text("trial,onset_s,source\n0,0.5,manual\n")
    r = cli("label", "apply", f"dataset={d}", f"labels={labels}", world=world)
    assert r.returncode == 0, r.stderr
    assert snapshot(d / "data/raw", d / "data/NOTES.md", d / "data/extra") == user
    warns: list[str] = []
    assert validate(d, warnings=warns)["counts"]["trials"] == 2
    assert any("NOTES.md" in x for x in warns)
    r = cli("validate", f"dataset={d}", world=world)  # other files: a warning, not a failure
    assert r.returncode == 0 and "NOTES.md" in r.stderr, r.stderr


# -- a download whose cache was altered ------------------------------------------------------


def test_altered_download_cache_is_reverified(world: World) -> None:
    from snapfit.dataset.publish import publish

    pub = world.root / "pub"
    entry = publish(world.good, pub, "tiny", url_base=(pub).as_uri())
    (world.root / "registry.yaml").write_text(json.dumps({"datasets": entry}))
    cache = world.root / "dlcache"
    args = ["download", "name=tiny", "registry=registry.yaml", f"cache_dir={cache}"]
    r = cli(*args, world=world)
    assert r.returncode == 0 and "verified" in r.stdout, r.stderr
    (ds,) = (cache / "datasets").iterdir()
    p = ds / FIRST
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0xFF
    p.write_bytes(bytes(b))  # same size: only the sha256 tells
    before = snapshot(ds)
    assert_one_line(cli(*args, world=world), "altered", "force=true")
    assert snapshot(ds) == before


# -- a full disk, simulated by a file-size limit ----------------------------------------------


def _small_files() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))


def test_full_disk_train_leaves_no_temp(world: World) -> None:
    out = world.root / "cases" / "fsize"
    args = ["train", f"dataset={world.good}", f"out={out}", *TRAIN_FAST]
    assert_one_line(cli(*args, world=world, preexec=_small_files), "cannot write")
    assert not list(out.glob(".*")), list(out.iterdir())
    assert not (out / "checkpoint").exists() and not (out / "metrics.json").exists()


def test_full_disk_append_keeps_dataset(world: World) -> None:
    d = world.copy("fsize-append")
    before = snapshot(d)
    assert_one_line(
        cli("ingest", f"csv={world.csv}", f"out={d}", world=world, preexec=_small_files)
    )
    assert validate(d)["counts"]["trials"] == 24
    assert snapshot(d) == before


# -- Ctrl-C while the heavy modules import ----------------------------------------------------


def _as_from_a_shell() -> None:
    """The child starts as a shell starts it, SIGINT at its default and unblocked. A child
    inherits an ignored or blocked SIGINT, and in the full suite (xdist, under load) the
    signal was lost twice (exit 0, training ran on) while every run of this test alone
    passed: it tests snapfit, not what an earlier test left in this worker."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def test_sigint_during_imports(world: World) -> None:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "SNAPFIT_CACHE": str(world.cache)}
    args = [SNAPFIT, "train", f"dataset={world.good}", f"out={world.root / 'cases' / 'int'}"]
    p = subprocess.Popen(
        args,
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=_as_from_a_shell,
    )
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode in (2, 130), (p.returncode, err)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert len(err.strip().splitlines()) == 1, err
