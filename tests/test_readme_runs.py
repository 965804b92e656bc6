"""Every command line README.md's ```bash blocks show runs, in README order, as shown.

`tests/test_readme.py` only composes the `snapfit ...` lines; this module executes them:
each line is read from README.md at test time (never a copied list), split the way a
shell splits it, and run as a real subprocess (the venv's `snapfit` console script and
`python`), one after another in one temporary workspace (the cwd, so the README's
relative paths such as `data/paper`, `runs/snapnet` and `report/dataset` resolve there).
Each must exit 0 and leave the files the README says it writes. The ```python snippets
run too, as `python -c`, once `report/dataset` exists.

Lines run as shown plus scale overrides: `SCALE` appends small-scale overrides per
command (hydra takes the last value of a key, argparse the last of an option), so that
the whole module fits in a few minutes on 2 cores. Nothing else of a line changes,
except where a rule says so:

* the publish line's `url_base` host becomes a real HTTP server on 127.0.0.1, serving
  the archive the line writes (http is allowed on loopback only);
* inputs the README assumes from earlier steps (`report/` from `make demo`, `rec.mcap`,
  `session.mcap`, `long.csv`, `labels.csv`, `runs/my_ds`, `my_registry.yaml`, the sweep
  named by `bench aggregate dir=...`) are made first, by the real tools (`snapfit synth`,
  the MCAP writer of the ingest tests, the exporter, the earlier lines' own outputs).

`NOT_RUN` lists the lines that cannot run here, each with its reason; they are only
composed (or checked as far as this machine allows). A README line that matches no
rule fails the test with the line in the message: give it a rule here.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from http.server import SimpleHTTPRequestHandler
from pathlib import Path
from urllib.parse import urlparse

import pandas as pd
import pytest
import yaml

from loopback import LoopbackServer
from snapfit.app import check_overrides
from snapfit.cli import COMMANDS
from snapfit.dataset import open_dataset, write_dataset
from snapfit.dataset.export import export_trials
from snapfit.dataset.mapping import load_mapping
from test_readme import README, readme_commands, split_command
from trialgen import channels, fixture_trials

sys.path.insert(0, str(Path(__file__).parent / "ingest"))
from bag_recording import write_lab_folder  # noqa: E402
from ingest_recording import write_recording  # noqa: E402 - tests/ingest is not a package

BIN = Path(sys.executable).parent  # the venv's console scripts (`snapfit`, `rerun`)
TIMEOUT_S = 300  # one command; the whole module takes a few minutes


# -- the README's lines -------------------------------------------------------------------
def readme_lines() -> list[str]:
    """Every command line of the ```bash blocks, in order. A line starting with `#` is
    the wrapped comment of the line above, not a command."""
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), flags=re.S)
    lines = [ln.strip() for b in blocks for ln in b.splitlines()]
    return [ln for ln in lines if ln and not ln.startswith("#")]


def readme_python_blocks() -> list[str]:
    """The README's ```python snippets (run against the workspace's report/dataset)."""
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def words_of(line: str) -> list[str]:
    return shlex.split(line, comments=True)  # as bash splits it, the trailing comment dropped


def key_of(line: str) -> str:
    """The rule key: `snapfit <command>`'s command, `python -m <module> <area>`,
    `python -c <first module imported>`, else the first two words (`make demo`)."""
    words = words_of(line)
    if words[0] == "snapfit":
        return split_command(line)[0]
    if words[:2] == ["python", "-m"]:
        return " ".join(words[:4])
    if words[:2] == ["python", "-c"]:
        m = re.match(r"import ([\w.]+)", words[2])
        return f"python -c {m.group(1) if m else '?'}"
    return " ".join(words[:2])


def hydra_args(words: list[str]) -> dict[str, str]:
    return dict(w.split("=", 1) for w in words if "=" in w and not w.startswith("-"))


# -- the workspace ------------------------------------------------------------------------
class Loopback(LoopbackServer):
    """A real HTTP server on 127.0.0.1 serving one directory (stopped by the workspace)."""

    def __init__(self, root: Path) -> None:
        class Quiet(SimpleHTTPRequestHandler):
            def log_message(self, *args: object) -> None:  # keep pytest's output clean
                pass

        super().__init__(partial(Quiet, directory=str(root)))


@dataclass
class Run:
    line: str
    argv: list[str]
    proc: subprocess.CompletedProcess
    wall_s: float
    new_sweeps: list[Path]  # multirun/<app>/<date> dirs this command created

    @property
    def args(self) -> dict[str, str]:
        return hydra_args(self.argv)


@dataclass
class Workspace:
    root: Path
    env: dict[str, str]
    runs: list[Run] = field(default_factory=list)
    server: Loopback | None = None

    def sweeps(self) -> set[Path]:
        return set((self.root / "multirun").glob("*/*"))

    def run(self, line: str, argv: list[str], env: dict[str, str] | None = None) -> Run:
        exe = {"snapfit": str(BIN / "snapfit"), "python": sys.executable}.get(argv[0], argv[0])
        before = self.sweeps()
        t0 = time.perf_counter()
        proc = subprocess.run(
            [exe, *argv[1:]],
            cwd=self.root,
            env={**self.env, **(env or {})},
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
        )
        r = Run(line, argv, proc, time.perf_counter() - t0, sorted(self.sweeps() - before))
        self.runs.append(r)
        assert proc.returncode == 0, (
            f"README line failed (exit {proc.returncode}):\n  {line}\nran: {shlex.join(argv)}\n"
            f"--- stdout (tail)\n{proc.stdout[-3000:]}\n--- stderr (tail)\n{proc.stderr[-3000:]}"
        )
        return r

    def snapfit(self, *args: str) -> Run:
        """A setup step by the real CLI (not a README line)."""
        return self.run(f"(setup) snapfit {shlex.join(args)}", ["snapfit", *args])

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()
            self.server = None


# -- setup: what the README assumes exists ------------------------------------------------
def make_report(ws: Workspace) -> None:
    """`report/` as `make demo` leaves it, at test scale: `report/dataset` is a tiny
    `snapfit synth` with a wider misalignment spread, so that it holds the jams,
    and the usb_c test trials, that the viz lines filter for. (`report/closedloop`
    comes later, from the README's own closed-loop sweep: see `take_demo_episodes`.)"""
    ws.snapfit(*REPORT_SYNTH)
    trials = open_dataset(ws.root / "report/dataset").trials
    assert (trials["outcome"] == "jam").any(), "report/dataset needs a jam for the viz line"
    assert ((trials["part"] == "usb_c") & (trials["split"] == "test")).any()


# The stored split is 80/10/10 per part with rounding, so a part needs 6 trials to get a
# test trial: 30 over the tiny preset's 5 parts. The lateral spread beyond the parts'
# 1-1.5 mm capture ranges makes jams.
SYNTH_SCALE = ("preset=tiny", "n_trials=30")
REPORT_SYNTH = ("synth", *SYNTH_SCALE, "out=report/dataset", "misalign_sd_mm=1.5", "progress=false")


def take_demo_episodes(ws: Workspace, argv: list[str]) -> list[str]:
    """`report/closedloop/<job>/episodes/...` is the demo's `closedloop -m` sweep: copy
    the sweep the README's own `snapfit closedloop -m controller=position,impedance,vic`
    line made (same jobs in the same order) to where the viz line looks."""
    made = [
        s for r in ws.runs if r.argv[:3] == ["snapfit", "closedloop", "-m"] for s in r.new_sweeps
    ]
    assert made, "the closed-loop section's `closedloop -m` line made no sweep"
    dst = ws.root / "report" / "closedloop"
    if not dst.exists():
        shutil.copytree(made[0], dst, symlinks=True)
    return argv


def name_the_sweep(ws: Workspace, argv: list[str]) -> list[str]:
    """`bench aggregate dir=multirun/bench/<the README author's date>`: give the newest
    sweep the lines above made that name, without its tables, so the line rebuilds them."""
    target = ws.root / hydra_args(argv)["dir"]
    made = [s for r in ws.runs if r.argv[:3] == ["snapfit", "bench", "-m"] for s in r.new_sweeps]
    assert made, "no `snapfit bench -m` line ran before `bench aggregate`"
    if not target.exists():
        shutil.copytree(made[-1], target, symlinks=True)
        shutil.rmtree(target / "tables", ignore_errors=True)
        shutil.rmtree(target / "plots", ignore_errors=True)
    return argv


def make_recordings(ws: Workspace, argv: list[str]) -> list[str]:
    """The ingest section's inputs, made once before its first line:

    * `rec.mcap`: the ingest tests' known-signal ROS 2 recording (real CDR, offsets, gaps);
    * `session.mcap`: three trials exported by the real exporter with 3 s of silence
      between them (what `split.by=gaps` cuts on);
    * `long.csv` + `labels.csv`: a long table (t, trial, one column per channel) of the
      same trials, and their onsets, so it appends to the same `lab_ds`.
    """
    if (ws.root / "rec.mcap").exists():
        return argv
    write_recording(ws.root / "rec.mcap")
    src = ws.root / "fixture_ds"
    write_dataset(src, fixture_trials(3, start=10), channels())
    ds = open_dataset(src)
    export_trials(
        ds, list(ds.trials.index), ws.root / "session.mcap", load_mapping("paper_fr3"), gap_s=3.0
    )
    frames, labels = [], ["trial,onset_s,source"]
    for tid in ds.trials.index:
        t, x, names = ds.read_arrays(int(tid))
        new_id = 100 + int(tid)  # clear of the ids the MCAP ingests take
        frames.append(pd.DataFrame({"t": t, "trial": new_id, **dict(zip(names, x.T, strict=True))}))
        onsets = list(ds.trials.loc[tid, "snap_times"])
        labels.append(f"{new_id},{onsets[0] if onsets else ''},manual")
    pd.concat(frames).to_csv(ws.root / "long.csv", index=False)
    (ws.root / "labels.csv").write_text("\n".join(labels) + "\n")
    return argv


def make_bag_folder(ws: Workspace, argv: list[str]) -> list[str]:
    """The walk-through's `lab_bags/`: a ROS 1 .bag, a rosbag2 .db3 and a rosbag2 .mcap
    written with rosbags' writers, plus the manifest and labels the README shows."""
    if not (ws.root / "lab_bags").exists():
        write_lab_folder(ws.root)
    return argv


def edit_proposals(ws: Workspace, argv: list[str]) -> list[str]:
    """The README's "edit, then:" between propose and apply, done as a user would: keep
    each proposal where the trial has no label yet, confirm the stored onset where it
    has one (a conflicting onset is refused without force=true, by design)."""
    path = ws.root / hydra_args(argv)["labels"]
    df = pd.read_csv(path, dtype={"current_onsets": str})
    for i, cur in df["current_onsets"].items():
        if isinstance(cur, str) and cur.strip():
            df.loc[i, "onset_s"] = float(cur.split()[0])
    df["source"] = "manual"
    df.to_csv(path, index=False)
    return argv


def serve_published(ws: Workspace, argv: list[str]) -> list[str]:
    """`url_base=https://data.example.org/snapfit`: the same path on a real server on
    127.0.0.1, whose files are the publish line's `out=` directory."""
    args = hydra_args(argv)
    shown = urlparse(args["url_base"])
    www = ws.root / "www"
    (www / shown.path.strip("/")).parent.mkdir(parents=True, exist_ok=True)
    (www / shown.path.strip("/")).symlink_to(ws.root / args["out"], target_is_directory=True)
    ws.server = Loopback(www)
    shutil.copytree(ws.root / "report/dataset", ws.root / args["dataset"], symlinks=True)
    return [
        f"url_base={ws.server.url}{shown.path}" if w.startswith("url_base=") else w for w in argv
    ]


def write_registry(ws: Workspace, argv: list[str]) -> list[str]:
    """`registry=my_registry.yaml`: the entry the publish line printed, pasted under
    `datasets:` as its output says to."""
    printed = next(r for r in reversed(ws.runs) if r.argv[:2] == ["snapfit", "publish"])
    entry = yaml.safe_load(printed.proc.stdout.split("):\n", 1)[1])
    (ws.root / hydra_args(argv)["registry"]).write_text(yaml.safe_dump({"datasets": entry}))
    return argv


# -- checks: what the README says each line writes ----------------------------------------
def files(root: Path, *patterns: str) -> None:
    for p in patterns:
        assert list(root.glob(p)), f"expected {p} under {root}"


def sweep_ok(sweep: Path) -> None:
    """A bench job never exits non-zero (a failure becomes a `failed` row), so the
    records are what says the sweep worked."""
    records = [json.loads(p.read_text()) for p in sweep.glob("**/result.json")]
    assert records, f"no result.json under {sweep}"
    bad = [(r.get("choices"), r.get("error")) for r in records if r["status"] != "ok"]
    assert not bad, f"failed bench jobs in {sweep}: {bad}"
    files(sweep, "tables/*.md", "tables/*.csv")


def check_synth(ws: Workspace, r: Run) -> None:
    out = ws.root / r.args["out"]
    files(out, "meta/info.json", "meta/trials.parquet", "data/chunk-*/file-*.parquet")
    if r.args.get("audio") == "true":
        files(out, "audio/*")


def check_plot(ws: Workspace, r: Run) -> None:
    files(ws.root / r.args["dataset"], "plots/snap_signatures.png", "plots/modalities_trial_*.png")


def check_train(ws: Workspace, r: Run) -> None:
    out = ws.root / r.args["out"]
    files(out, "metrics.json", "checkpoint/config.json", "checkpoint/normalizer.json")
    state = {"threshold": "checkpoint/threshold.json"}
    files(out, state.get(r.args.get("model", ""), "checkpoint/model.safetensors"))


def check_bench(ws: Workspace, r: Run) -> None:
    assert len(r.new_sweeps) == 1, f"expected one new sweep dir, got {r.new_sweeps}"
    sweep_ok(r.new_sweeps[0])
    if "-m" not in r.argv:
        check_stdout(" s wall")(ws, r)  # "prints the wall time"


def check_aggregate(ws: Workspace, r: Run) -> None:
    sweep_ok(ws.root / r.args["dir"])  # tables/ rebuilt: name_the_sweep removed them


def check_closedloop(ws: Workspace, r: Run) -> None:
    if "-m" in r.argv:
        assert len(r.new_sweeps) == 1, f"expected one new sweep dir, got {r.new_sweeps}"
        out = r.new_sweeps[0]
        files(out, "table.md", "table.csv", "*/episodes/trial-000/episode.json")
    else:
        out = ws.root / r.args.get("out", "closedloop-out")
        files(out, "table.md", "episodes/trial-000/episode.json")
        if r.args.get("controller", "vic") == "vic":
            files(out, "vic_schedule.png")  # "every job plots both (vic_schedule.png)"


def check_stdout(*needles: str) -> Callable[[Workspace, Run], None]:
    def check(ws: Workspace, r: Run) -> None:
        for n in needles:
            assert n in r.proc.stdout, f"{n!r} not in the output of {r.line}:\n{r.proc.stdout}"

    return check


def check_out_file(ws: Workspace, r: Run) -> None:
    out = ws.root / r.args["out"]
    assert out.is_file() and out.stat().st_size > 0, f"{r.line} wrote no {out}"


def check_ingest(ws: Workspace, r: Run) -> None:
    ds = open_dataset(ws.root / r.args["out"])
    assert len(ds) > 0


def check_dry_run(ws: Workspace, r: Run) -> None:
    assert "nothing written" in r.proc.stdout, r.proc.stdout
    assert not (ws.root / r.args["out"]).exists(), f"{r.line} wrote {r.args['out']}"


def check_label_apply(ws: Workspace, r: Run) -> None:
    ds = open_dataset(ws.root / r.args["dataset"])
    assert ds.info["provenance"]["writes"][-1]["command"] == "label apply", r.proc.stdout


def check_publish(ws: Workspace, r: Run) -> None:
    files(ws.root / r.args["out"], f"{r.args['name']}-v{r.args.get('version', '1')}.tar.gz")


def check_download(ws: Workspace, r: Run) -> None:
    assert "verified" in r.proc.stdout
    files(ws.root / "cache", f"datasets/{r.args['name']}-*/meta/info.json")
    ws.close()  # offline from here on: the next line reads the cached copy


def check_open_offline(ws: Workspace, r: Run) -> None:
    assert r.proc.stdout.strip() == str(len(open_dataset(ws.root / "runs/my_ds")))


# -- the rules ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Rule:
    scale: tuple[str, ...] = ()  # appended to the shown line (small-scale overrides)
    before: Callable[[Workspace, list[str]], list[str]] | None = None  # setup; may rewrite argv
    check: Callable[[Workspace, Run], None] | None = None
    env: tuple[tuple[str, str], ...] = ()


# hydra.launcher.n_jobs=1: joblib then runs the jobs in the sweep's own process, one after
# another; with two workers each would first import torch, which costs more than the jobs
BENCH_SCALE = ("preset=tiny", "synth.n_trials=30", "hydra.launcher.n_jobs=1")
TRAIN_SCALE = ("train.epochs=1", "train.patience=1", "train.max_windows=400")
# closed loop: one trial per scheme, and the DS integration step the speed benchmark's
# --fast uses (shorter episodes; the pipeline is the same)
LOOP_SCALE = ("trials=1", "ds.lookahead_s=0.05")

# (rule key, regex the line must match, rule): the first match wins
SCALE: list[tuple[str, str, Rule]] = [
    ("validate", "", Rule(check=check_stdout("valid snapfit/1 dataset"))),
    ("info", "", Rule(check=check_stdout("trials"))),
    ("python -c duckdb", "", Rule(check=check_stdout("trial_id"))),
    # the paper / quick presets synthesise 500 / 120 trials: the tiny preset's 16 instead
    ("synth", r"preset=(paper|quick)", Rule(SYNTH_SCALE, check=check_synth)),
    ("synth", r"preset=tiny", Rule(check=check_synth)),
    ("plot", "", Rule(check=check_plot)),
    # the per-step costs on fewer steps, and not the 500-trial paper-preset synthesis
    (
        "python -m snapfit.benchmarks.speed sim",
        "",
        Rule(("--no-paper", "--steps", "300"), check=check_stdout("fr3: bare mj_step")),
    ),
    ("train", "", Rule(TRAIN_SCALE, check=check_train)),
    ("eval", "", Rule(check=check_stdout("snapnet on"))),
    # every bench line at the tiny preset's scale (the preset lines: one table; every job
    # one epoch), its synthetic dataset (no dataset=) as large as the synth lines'
    ("bench", r"preset=(quick|paper)", Rule(BENCH_SCALE, check=check_bench)),
    ("bench", r"^snapfit bench -m ", Rule(BENCH_SCALE, check=check_bench)),
    ("bench aggregate", "", Rule(before=name_the_sweep, check=check_aggregate)),
    ("closedloop", "", Rule(LOOP_SCALE, check=check_closedloop)),
    (
        "python -m snapfit.benchmarks.speed closedloop",
        "",
        Rule(("--fast",), check=check_stdout("detector=snapnet", "checkpoint: runs/snapnet-hold")),
    ),
    ("viz", r"episode=report/closedloop", Rule(before=take_demo_episodes, check=check_out_file)),
    ("viz", "", Rule(check=check_out_file)),
    ("ingest", r"bag=lab_bags .*dry_run=true", Rule(before=make_bag_folder, check=check_dry_run)),
    ("ingest", r"bag=lab_bags ", Rule(before=make_bag_folder, check=check_ingest)),
    ("ingest", "", Rule(before=make_recordings, check=check_ingest)),
    ("export", "", Rule(check=check_out_file)),
    ("label propose", "", Rule(check=check_out_file)),
    ("label apply", "", Rule(before=edit_proposals, check=check_label_apply)),
    ("publish", "", Rule(before=serve_published, check=check_publish)),
    ("download", "", Rule(before=write_registry, check=check_download)),
    # "offline once cached": the server is stopped by now; the name resolves through the
    # registry the download line's comment exports (`export SNAPFIT_REGISTRY=...`)
    (
        "python -c snapfit.loaders",
        "",
        Rule(env=(("SNAPFIT_REGISTRY", "my_registry.yaml"),), check=check_open_offline),
    ),
]


def _compose(line: str) -> None:
    name, args = split_command(line)
    check_overrides(COMMANDS[name].config, args)


def _rerun_reads(ws: Workspace | None, line: str) -> None:
    """The viewer needs a display. What can be checked without one: the file it opens was
    written by a viz line above, and the venv's `rerun` executable, the one the line
    calls, loads and interprets it (`rerun rrd verify`)."""
    words = words_of(line)
    assert (BIN / words[0]).is_file(), f"the venv has no `{words[0]}` executable"
    if ws is None:
        return
    rrd = ws.root / words[1]
    assert rrd.is_file() and rrd.stat().st_size > 0, f"{rrd} was not written"
    ws.run(f"(instead of) {line}", [str(BIN / words[0]), "rrd", "verify", words[1]])


# (regex on the line, reason, what is checked instead)
NOT_RUN: list[tuple[str, str, Callable[[Workspace | None, str], None]]] = [
    (
        r"^make demo\b",
        "the demo is its own CI step (7 min); its commands are the lines below",
        lambda ws, line: check_overrides("demo", []),
    ),
    (r"^make test\b", "the test suite itself, which runs this module", lambda ws, line: None),
    (r"hydra/launcher=submitit_slurm", "needs a SLURM cluster", lambda ws, line: _compose(line)),
    (r"^rerun ", "opens the rerun viewer, which needs a display", _rerun_reads),
]


def rule_for(line: str) -> Rule | None:
    key = key_of(line)
    for k, pattern, rule in SCALE:
        if k == key and re.search(pattern, line):
            return rule
    return None


def not_run(line: str) -> tuple[str, Callable[[Workspace | None, str], None]] | None:
    for pattern, reason, check in NOT_RUN:
        if re.search(pattern, line):
            return reason, check
    return None


# -- tests --------------------------------------------------------------------------------
def test_every_readme_line_has_a_rule() -> None:
    """Cheap and first: a new README command fails here, by name, before anything runs."""
    lines = readme_lines()
    assert set(readme_commands()) <= set(lines)  # the compose test's lines are all here
    missing = [ln for ln in lines if not_run(ln) is None and rule_for(ln) is None]
    assert not missing, (
        "README lines with no rule in tests/test_readme_runs.py (add one to SCALE, or to "
        "NOT_RUN with the reason it cannot run): " + "; ".join(missing)
    )
    for ln in lines:
        if (skip := not_run(ln)) is not None:
            skip[1](None, ln)  # compose-only lines must at least compose


@pytest.mark.slow
def test_readme_lines_run(tmp_path_factory: pytest.TempPathFactory) -> None:
    root = tmp_path_factory.mktemp("readme")
    env = dict(
        os.environ,
        PATH=f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",  # `python`, `snapfit` = venv's
        SNAPFIT_CACHE=str(root / "cache"),  # bench datasets and downloads stay in the workspace
        OMP_NUM_THREADS="1",
        MPLBACKEND="Agg",
    )
    env.pop("SNAPFIT_REGISTRY", None)
    ws = Workspace(root, env)
    try:
        make_report(ws)
        for i, code in enumerate(readme_python_blocks()):
            ws.run(f"(README python block {i + 1})", ["python", "-c", code])
        for line in readme_lines():
            if (skip := not_run(line)) is not None:
                skip[1](ws, line)
                continue
            rule = rule_for(line)
            assert rule is not None, f"README line has no rule in this module: {line}"
            argv = [*words_of(line), *rule.scale]
            if rule.before is not None:
                argv = rule.before(ws, argv)
            r = ws.run(line, argv, dict(rule.env))
            if rule.check is not None:
                rule.check(ws, r)
    finally:
        ws.close()
        timings = "\n".join(f"{r.wall_s:6.1f} s  {r.line}" for r in ws.runs)
        print(f"README lines run ({sum(r.wall_s for r in ws.runs):.0f} s):\n{timings}")
