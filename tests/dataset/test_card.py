"""The dataset card: README.md with HF YAML front matter, written with the metadata,
read by ``datasets.load_dataset``, and carried by ``snapfit publish``."""

from __future__ import annotations

import io
import tarfile
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import yaml

from snapfit.dataset import write_dataset
from snapfit.dataset.publish import publish
from snapfit.dataset.validate import validate
from trialgen import channels, fixture_trials


def _front_matter(text: str) -> dict:
    assert text.startswith("---\n")
    return yaml.safe_load(text.split("---\n", 2)[1])


def test_every_written_dataset_has_a_card_from_its_info(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write_dataset(root, fixture_trials(5), channels(), trials_per_file=2)
    card = root / "README.md"
    assert card.is_symlink() and card.readlink() == Path("meta/README.md")
    meta = _front_matter(card.read_text())
    assert meta["license"] == "cc-by-4.0"
    assert meta["configs"] == [{"config_name": "default", "data_files": "data/*/*.parquet"}]
    feats = {f["name"]: f["dtype"] for f in meta["dataset_info"]["features"]}
    schema = pq.read_schema(root / "data/chunk-000/file-000.parquet")
    assert list(feats) == schema.names  # every column, in the files' order
    assert feats["trial_id"] == "int64" and feats["t"] == "float64"
    assert feats["joint_vel_0"] == "float32"
    assert "arxiv:2511.18153" in meta["tags"]
    text = card.read_text()
    assert "eprint        = {2511.18153}" in text and "5 trials" in text
    info = validate(root)  # the card breaks neither the validator ...
    assert not any("README" in f for f in info["files"])  # ... nor the sha256 table
    # an append rewrites the card with the new metadata, in the same commit
    write_dataset(root, fixture_trials(2, start=5), channels())
    assert "7 trials" in card.read_text() and card.is_symlink()
    validate(root)


def test_a_user_readme_is_never_replaced(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    write_dataset(root, fixture_trials(3), channels())
    (root / "README.md").unlink()
    (root / "README.md").write_text("my notes\n")
    write_dataset(root, fixture_trials(1, start=3), channels())
    assert (root / "README.md").read_text() == "my notes\n"
    assert "4 trials" in (root / "meta/README.md").read_text()


def test_datasets_load_dataset_reads_the_cards_config(tmp_path: Path) -> None:
    import datasets

    root = tmp_path / "ds"
    trials = fixture_trials(4) + fixture_trials(1, start=4, robot="ur5")
    write_dataset(root, trials, channels(), trials_per_file=2)
    builder = datasets.load_dataset_builder(str(root), cache_dir=str(tmp_path / "hf"))
    assert builder.config.name == "default"
    files = [Path(f) for f in builder.config.data_files["train"]]
    assert sorted(f.relative_to(root.resolve()).as_posix() for f in files) == sorted(
        p.relative_to(root).as_posix() for p in root.glob("data/*/*.parquet")
    )  # the card's data_files: not meta/trials.parquet
    d = datasets.load_dataset(str(root), split="train", cache_dir=str(tmp_path / "hf"))
    assert len(d) == sum(t.n_samples for t in trials)
    assert d.features["joint_vel_0"] == datasets.Value("float32")
    assert d.features["t"] == datasets.Value("float64")
    ur5 = np.asarray(d["trial_id"]) == 4
    assert all(v is None for v in np.asarray(d["joint_vel_6"], dtype=object)[ur5])  # null


def test_publish_puts_the_card_at_the_archive_root(tmp_path: Path) -> None:
    write_dataset(tmp_path / "ds", fixture_trials(3), channels())
    publish(tmp_path / "ds", tmp_path / "out", "tiny", license="CC-BY-SA-4.0", description="x y")
    with tarfile.open(tmp_path / "out/tiny-v1.tar.gz") as tar:
        member = tar.getmember("tiny/README.md")
        assert member.isfile()  # a regular file, not the dataset's symlink
        text = tar.extractfile(member).read().decode()
        names = tar.getnames()
    meta = _front_matter(text)
    assert meta["license"] == "cc-by-sa-4.0" and meta["pretty_name"] == "tiny"
    assert "\nx y\n" in text and names.count("tiny/README.md") == 1
    assert io.StringIO(text).readline() == "---\n"
