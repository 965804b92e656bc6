"""``snapfit ingest`` plans before it works: every recording's topics against the mapping.

All problems of all recordings are collected first and reported in one message that
lists the topics each recording has (with their types) and proposes, by message type,
the topic for each stream the mapping could not find. The proposal is also printed
as a mapping YAML to save and pass as ``mapping_file=``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from snapfit.dataset.bags import Inventory, first_message
from snapfit.dataset.mapping import Mapping, StreamSpec
from snapfit.dataset.rosmsg import full_name, short_name
from snapfit.errors import SnapfitError

#: what a stream of each message type usually is, for a mapping proposed from scratch
_DEFAULT_STREAMS: dict[str, dict[str, Any]] = {
    "geometry_msgs/WrenchStamped": {
        "name": "load_cell",
        "stamp": "header",
        "channels": {"load_axial": "wrench.force.z", "load_shear": "wrench.force.x"},
    },
    "sensor_msgs/Imu": {
        "name": "imu",
        "stamp": "header",
        "channels": {f"acc_{a}": f"linear_acceleration.{a}" for a in "xyz"},
    },
}


@dataclass
class Plan:
    """What ingest will read: per recording, the streams found, and notes to print."""

    inventories: list[Inventory]
    notes: list[str] = field(default_factory=list)


def _tokens(s: str) -> set[str]:
    return {t for t in re.split(r"[^a-z0-9]+", s.lower()) if t}


def _candidates(inv: Inventory, s: StreamSpec, taken: set[str]) -> list[str]:
    """Present topics of the stream's message type, most similar name first."""
    want = short_name(s.type) if s.type else None
    same = [
        t.topic
        for t in inv.topics.values()
        if t.topic not in taken and (want is None or short_name(t.type) == want)
    ]
    key = _tokens(s.topic) | _tokens(s.name)
    return sorted(same, key=lambda t: (-len(_tokens(t) & key), t))


def _stream_yaml(s: StreamSpec, topic: str) -> dict[str, Any]:
    d: dict[str, Any] = {"topic": topic, "type": full_name(s.type) if s.type else ""}
    if s.encoding != "cdr":
        d["encoding"] = s.encoding
    d["stamp"] = s.stamp
    if s.optional:
        d["optional"] = True
    d["channels"] = {
        c.name: (c.expr.text if c.scale == 1.0 else {"expr": c.expr.text, "scale": c.scale})
        for c in s.channels
    }
    return d


def _joint_stream(inv: Inventory, topic: str) -> dict[str, Any]:
    msg = first_message(inv.path, topic)
    names = [str(n) for n in getattr(msg, "name", [])][:7] if msg is not None else []
    return {
        "topic": topic,
        "type": "sensor_msgs/msg/JointState",
        "stamp": "header",
        "effort": "measured",  # or external: what the driver's effort field holds
        "joint_names": names or ["<joint names>"],
        "joint_fields": {
            "position": "joint_pos",
            "velocity": "joint_vel",
            "effort": "joint_effort",
        },
    }


def suggest(mapping: Mapping, inv: Inventory) -> tuple[dict[str, str], dict[str, Any]]:
    """(hydra overrides {stream: topic}, a full mapping dict) proposed for ``inv``."""
    present = set(inv.topics)
    taken = {s.topic for s in mapping.streams if s.topic in present}
    overrides: dict[str, str] = {}
    streams: dict[str, Any] = {}
    for s in mapping.streams:
        topic = s.topic
        if topic not in present:
            cands = _candidates(inv, s, taken)
            if not cands:
                continue
            topic = cands[0]
            taken.add(topic)
            overrides[s.name] = topic
        streams[s.name] = _stream_yaml(s, topic)
        named = {c.expr.name for c in s.channels if c.expr.kind == "named"}
        if named and short_name(s.type) == "sensor_msgs/JointState":
            msg = first_message(inv.path, topic)
            found = {str(n) for n in getattr(msg, "name", [])} if msg is not None else set()
            if found and not named & found:  # another robot's joint names: take the recording's
                streams[s.name] = _joint_stream(inv, topic)
    # types the mapping does not cover: the usual stream for that type
    for t in inv.topics.values():
        if t.topic in taken:
            continue
        kind = short_name(t.type)
        if kind == "sensor_msgs/JointState" and not any(
            v.get("type", "").endswith("JointState") for v in streams.values()
        ):
            streams["joints"] = _joint_stream(inv, t.topic)
            taken.add(t.topic)
        elif kind in _DEFAULT_STREAMS:
            d = dict(_DEFAULT_STREAMS[kind])
            name = d.pop("name")
            if name not in streams:
                streams[name] = {"topic": t.topic, "type": full_name(t.type), **d}
                taken.add(t.topic)
    out: dict[str, Any] = {"name": f"suggested from {inv.path.name}", "robot": mapping.robot}
    out["streams"] = streams
    for key, ev in (("labels", mapping.labels), ("trials", mapping.trials)):
        if ev is None:
            continue
        topic = ev.topic
        if topic not in present:
            bools = [
                x.topic
                for x in inv.topics.values()
                if short_name(x.type) == short_name(ev.type) and x.topic not in taken
            ]
            bools.sort(key=lambda x: (-len(_tokens(x) & _tokens(ev.topic)), x))
            if not bools:
                continue
            topic = bools[0]
            taken.add(topic)
        out[key] = {"topic": topic, "type": full_name(ev.type), "field": ev.expr.text}
    return overrides, out


def check(mapping: Mapping, inventories: list[Inventory], labels_given: bool = False) -> Plan:
    """Compare every recording with the mapping; raise one error listing every problem.

    What is not an error (an optional stream or the label topic absent, topics nobody
    maps) becomes a note, one line per kind of note naming the recordings."""
    plan = Plan(inventories)
    notes: dict[str, list[str]] = {}
    problems: list[str] = []
    worst: Inventory | None = None
    for inv in inventories:
        missing, wrong = [], []
        for s in mapping.streams:
            info = inv.topics.get(s.topic)
            if info is None:
                if s.optional:
                    note = (
                        f"optional stream {s.name!r} (topic {s.topic!r}) is not in the "
                        "recording; its channels are null"
                    )
                    notes.setdefault(note, []).append(inv.path.name)
                else:
                    missing.append(f"{s.topic!r} (stream {s.name!r}, {s.type or '?'})")
            elif s.type and short_name(info.type) != short_name(s.type):
                wrong.append(
                    f"topic {s.topic!r} carries {info.type!r}, stream {s.name!r} expects "
                    f"{full_name(s.type)}"
                )
        ev = mapping.labels
        if ev is not None and ev.topic not in inv.topics and not labels_given:
            note = (
                f"snap label topic {ev.topic!r} is not in the recording and no labels=FILE "
                "is given: its trials have no snap labels"
            )
            notes.setdefault(note, []).append(inv.path.name)
        unmapped = sorted(
            set(inv.topics)
            - {s.topic for s in mapping.streams}
            - {e.topic for e in (mapping.labels, mapping.trials) if e is not None}
        )
        if unmapped and len(unmapped) < len(inv.topics):
            notes.setdefault(f"topics not mapped (ignored): {unmapped}", []).append(inv.path.name)
        if missing or wrong:
            worst = worst or inv
            what = []
            if missing:
                what.append(f"mapped topic(s) not in the recording: {'; '.join(missing)}")
            if wrong:
                what.append(f"wrong type: {'; '.join(wrong)}")
            problems.append(f"{inv.path}: {', '.join(what)}; it has {inv.describe()}")
    for note, files in notes.items():
        shown = ", ".join(files[:5]) + (f" and {len(files) - 5} more" if len(files) > 5 else "")
        plan.notes.append(f"{len(files)} recording(s) ({shown}): {note}")
    if not problems:
        return plan
    overrides, proposal = suggest(mapping, worst)
    text = yaml.safe_dump(proposal, sort_keys=False, width=100)
    print(f"# suggested mapping for {worst.path.name} (by message type); save it as a file and")
    print("# pass mapping_file=FILE, or give the topic overrides named in the error")
    print(text, end="")
    hint = " ".join(f"mapping.streams.{k}.topic={v}" for k, v in overrides.items())
    n = len(problems)
    raise SnapfitError(
        f"{n} of {len(inventories)} recording(s) do not match mapping {mapping.name!r}: "
        + " | ".join(problems)
        + (f" | suggested: {hint}" if hint else " | no topic of the mapped types to suggest")
        + " (a full suggested mapping is printed on stdout)"
    )


def describe(plan: Plan, trials_by_file: dict[Path, list[Any]]) -> list[str]:
    """The dry-run plan: per recording its streams (rate, span) and the trials it yields."""
    lines = []
    for inv in plan.inventories:
        trials = trials_by_file.get(inv.path, [])
        dur = (inv.end_ns - inv.start_ns) / 1e9 if inv.start_ns is not None else 0.0
        lines.append(f"{inv.path.name}: {dur:.2f} s, {len(trials)} trial(s)")
        for tr in trials:
            ing = tr.meta.extra["ingest"]
            m = tr.meta
            lines.append(
                f"  trial {m.trial_id}: {tr.n_samples / 100.0:.2f} s from {ing['start_s']:.3f} s, "
                f"part {m.part}, outcome {m.outcome}, split {m.split or '(assigned)'}, "
                f"snaps {m.snap_times}, rates {ing['native_rate_hz']} Hz, "
                f"stream starts {ing.get('stream_start_s', {})} s"
            )
    return lines
