"""Topic -> channel mappings for ingest and export (``conf/mapping/<name>.yaml`` or a file).

A mapping names, per stream, the topic, its message type, where the time
stamp comes from, a constant clock offset, and one *field expression* per
channel. Expressions are evaluated on decoded messages (CDR objects or JSON
dicts alike):

``wrench.force.z``            a (dotted) field
``data[1]``                   an element of an array field
``position@fr3_joint1``       the element of ``position`` whose ``name`` entry is fr3_joint1
``norm(wrench.force.x, wrench.force.y)``   Euclidean magnitude (e.g. lateral shear)

A channel may instead be ``{expr: ..., scale: k}`` (unit conversion / sign).
JointState streams may list ``joint_names`` and ``joint_fields`` instead of 21
channel lines; they expand to ``joint_pos_0: position@<name0>`` and so on.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from snapfit.dataset.schema import MODALITIES, Channel, standard_channels
from snapfit.errors import SnapfitError

_FIELD = r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*"
_RE_NORM = re.compile(r"^norm\((.+)\)$")
_RE_INDEX = re.compile(rf"^({_FIELD})\[(\d+)\]$")
_RE_NAMED = re.compile(rf"^({_FIELD})@(\S+)$")
_RE_PATH = re.compile(rf"^{_FIELD}$")


def _num(v: Any) -> float:
    # JSON channels write null for a missing value
    return math.nan if v is None else float(v)


def _get(obj: Any, key: str) -> Any:
    if isinstance(obj, dict):
        return obj[key]
    return getattr(obj, key)


def _path_getter(path: str) -> Callable[[Any], Any]:
    keys = path.split(".")

    def get(msg: Any) -> Any:
        for k in keys:
            msg = _get(msg, k)
        return msg

    return get


@dataclass(frozen=True)
class Expr:
    """A parsed field expression: ``kind`` in path | index | named | norm."""

    text: str
    kind: str
    path: str  # the field (for norm: the first argument's field)
    index: int = 0
    name: str = ""
    args: tuple[Expr, ...] = ()

    @classmethod
    def parse(cls, text: str) -> Expr:
        s = str(text).strip()
        if m := _RE_NORM.match(s):
            args = tuple(cls.parse(a) for a in m.group(1).split(","))
            return cls(s, "norm", args[0].path, args=args)
        if m := _RE_INDEX.match(s):
            return cls(s, "index", m.group(1), index=int(m.group(2)))
        if m := _RE_NAMED.match(s):
            return cls(s, "named", m.group(1), name=m.group(2))
        if _RE_PATH.match(s):
            return cls(s, "path", s)
        raise ValueError(f"cannot parse field expression {text!r}")

    def compile(self) -> Callable[[Any], float]:
        """A function message -> float (NaN where the message lacks the value)."""
        if self.kind == "norm":
            fns = [a.compile() for a in self.args]
            return lambda msg: math.sqrt(sum(f(msg) ** 2 for f in fns))
        get = _path_getter(self.path)
        if self.kind == "path":
            return lambda msg: _num(get(msg))
        if self.kind == "index":
            i = self.index

            def at(msg: Any) -> float:
                arr = get(msg)
                return _num(arr[i]) if i < len(arr) else math.nan

            return at
        # named: the sibling ``name`` list of the field's parent gives the index
        parent = self.path.rsplit(".", 1)[0] if "." in self.path else ""
        names_of = _path_getter(f"{parent}.name" if parent else "name")
        wanted = self.name
        cache: dict[tuple[str, ...], int] = {}

        def named(msg: Any) -> float:
            names = tuple(names_of(msg))
            if names not in cache:
                cache[names] = names.index(wanted) if wanted in names else -1
            i = cache[names]
            arr = get(msg)
            # JointState may leave velocity/effort empty: absent, not zero
            return _num(arr[i]) if 0 <= i < len(arr) else math.nan

        return named


@dataclass(frozen=True)
class ChannelSpec:
    name: str
    expr: Expr
    scale: float = 1.0


def compile_channels(
    specs: tuple[ChannelSpec, ...] | list[ChannelSpec],
) -> Callable[[Any], list[float]]:
    """One function message -> [value per channel], fetching each array and each
    JointState name list once per message rather than once per channel (a 1 kHz
    JointState has 21 channels: this is most of the extraction time)."""
    named = [(k, c) for k, c in enumerate(specs) if c.expr.kind == "named"]
    others = [(k, c.expr.compile(), c.scale) for k, c in enumerate(specs) if c.expr.kind != "named"]
    fields = sorted({c.expr.path for _, c in named})
    get_field = {f: _path_getter(f) for f in fields}
    parents = {f: (f.rsplit(".", 1)[0] + ".name") if "." in f else "name" for f in fields}
    get_names = {p: _path_getter(p) for p in set(parents.values())}
    cache: dict[tuple[str, ...], dict[str, int]] = {}
    n = len(specs)

    def extract(msg: Any) -> list[float]:
        out = [math.nan] * n
        if named:
            index = {}
            for p, g in get_names.items():
                names = tuple(g(msg))
                if names not in cache:
                    cache[names] = {nm: i for i, nm in enumerate(names)}
                index[p] = cache[names]
            arrays = {f: get_field[f](msg) for f in fields}
            for k, c in named:
                arr = arrays[c.expr.path]
                i = index[parents[c.expr.path]].get(c.expr.name, -1)
                # JointState may leave velocity/effort empty: absent, not zero
                if 0 <= i < len(arr):
                    out[k] = _num(arr[i]) * c.scale
        for k, fn, scale in others:
            out[k] = fn(msg) * scale
        return out

    return extract


@dataclass(frozen=True)
class StreamSpec:
    """One topic feeding one or more channels."""

    name: str
    topic: str
    type: str  # ROS type (sensor_msgs/msg/JointState) or a JSON schema name
    encoding: str = "cdr"  # cdr | json
    stamp: str = "header"  # header (header.stamp) | log (MCAP log time)
    clock_offset_s: float = 0.0  # how far this stream's clock runs ahead of true time
    optional: bool = False
    channels: tuple[ChannelSpec, ...] = ()


@dataclass(frozen=True)
class EventSpec:
    """A Bool-like topic: snap labels (rising edges) or trial markers (high = in trial)."""

    topic: str
    type: str = "std_msgs/msg/Bool"
    encoding: str = "cdr"
    expr: Expr = field(default_factory=lambda: Expr.parse("data"))
    clock_offset_s: float = 0.0
    source: str = "ingest"


@dataclass(frozen=True)
class Mapping:
    name: str
    robot: str
    part: str
    streams: tuple[StreamSpec, ...]
    labels: EventSpec | None
    trials: EventSpec | None
    channel_info: dict[str, Channel]

    @property
    def channel_names(self) -> list[str]:
        return [c.name for s in self.streams for c in s.channels]

    def channels(self) -> list[Channel]:
        """The dataset channel table: standard channels in standard order, then others.

        Every ingested channel is nullable: any stream can drop out for longer
        than the interpolation limit, and those samples must be null, not invented.
        """
        names = self.channel_names
        std = [c for c in standard_channels() if c.name in names]
        others = [n for n in names if n not in {c.name for c in std}]
        out = [replace(self.channel_info.get(c.name, c), nullable=True) for c in std]
        for n in others:
            if n not in self.channel_info:
                raise SnapfitError(
                    f"channel {n!r} is not a standard channel; give its modality/unit/sensor/"
                    "mounting under `channel_info`",
                    self.name,
                )
            out.append(replace(self.channel_info[n], nullable=True))
        return out

    def with_offsets(self, offsets: dict[str, float]) -> Mapping:
        """Override per-stream clock offsets (``clock_offsets={joints: 0.003}``)."""
        known = {s.name for s in self.streams} | {"labels", "trials"}
        unknown = sorted(set(offsets) - known)
        if unknown:
            raise SnapfitError(
                f"clock_offsets for unknown stream(s) {unknown}; known {sorted(known)}"
            )
        streams = tuple(
            replace(s, clock_offset_s=float(offsets[s.name])) if s.name in offsets else s
            for s in self.streams
        )
        labels, trials = self.labels, self.trials
        if labels is not None and "labels" in offsets:
            labels = replace(labels, clock_offset_s=float(offsets["labels"]))
        if trials is not None and "trials" in offsets:
            trials = replace(trials, clock_offset_s=float(offsets["trials"]))
        return replace(self, streams=streams, labels=labels, trials=trials)


def _channel_specs(name: str, raw: dict[str, Any]) -> tuple[ChannelSpec, ...]:
    specs: list[ChannelSpec] = []
    joint_names = raw.get("joint_names") or []
    for fname, prefix in (raw.get("joint_fields") or {}).items():
        for j, jn in enumerate(joint_names):
            specs.append(ChannelSpec(f"{prefix}_{j}", Expr.parse(f"{fname}@{jn}")))
    for ch, spec in (raw.get("channels") or {}).items():
        if isinstance(spec, dict):
            specs.append(ChannelSpec(ch, Expr.parse(spec["expr"]), float(spec.get("scale", 1.0))))
        else:
            specs.append(ChannelSpec(ch, Expr.parse(spec)))
    if not specs:
        raise ValueError(f"stream {name!r} maps no channels")
    return tuple(specs)


def _event(raw: dict[str, Any] | None, default_source: str) -> EventSpec | None:
    if not raw:
        return None
    return EventSpec(
        topic=raw["topic"],
        type=raw.get("type", "std_msgs/msg/Bool"),
        encoding=raw.get("encoding", "cdr"),
        expr=Expr.parse(raw.get("field", "data")),
        clock_offset_s=float(raw.get("clock_offset_s", 0.0)),
        source=raw.get("source", default_source),
    )


_CONVENTION_KEYS = ("frame", "axis", "semantics")


def _channel_info(raw: dict[str, Any]) -> dict[str, Channel]:
    """``channel_info``: a full entry for a channel that is not standard, or for a standard
    one only the fields that differ (``{semantics: external}``, ``{frame: base_link}``).
    A stream's ``effort: measured|external`` sets the semantics of its joint_effort channels."""
    std = {c.name: c for c in standard_channels()}
    info: dict[str, Channel] = {}
    for sname, s in (raw.get("streams") or {}).items():
        if "effort" in s:
            for spec in _channel_specs(sname, s):
                if spec.name in std and std[spec.name].modality == "joint_effort":
                    info[spec.name] = replace(std[spec.name], semantics=str(s["effort"]))
    for ch, c in (raw.get("channel_info") or {}).items():
        base = info.get(ch) or std.get(ch)
        if base is not None:
            info[ch] = replace(base, **{k: str(v) for k, v in c.items()})
        else:
            extra = {k: str(c[k]) for k in _CONVENTION_KEYS if k in c}
            info[ch] = Channel(
                ch, c["modality"], c["unit"], c["sensor"], c["mounting"], True, **extra
            )
    return info


def parse_mapping(raw: dict[str, Any], name: str) -> Mapping:
    try:
        streams = []
        for sname, s in (raw.get("streams") or {}).items():
            streams.append(
                StreamSpec(
                    name=sname,
                    topic=s["topic"],
                    type=s.get("type", ""),
                    encoding=s.get("encoding", "cdr"),
                    stamp=s.get("stamp", "header"),
                    clock_offset_s=float(s.get("clock_offset_s", 0.0)),
                    optional=bool(s.get("optional", False)),
                    channels=_channel_specs(sname, s),
                )
            )
        info = _channel_info(raw)
        m = Mapping(
            name=name,
            robot=str(raw.get("robot", "unknown")),
            part=str(raw.get("part", "unknown")),
            streams=tuple(streams),
            labels=_event(raw.get("labels"), "ingest"),
            trials=_event(raw.get("trials"), "ingest"),
            channel_info=info,
        )
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise SnapfitError(f"bad mapping ({e.__class__.__name__}: {e})", name) from None
    if not m.streams:
        raise SnapfitError("mapping has no streams", name)
    dup = {n for n in m.channel_names if m.channel_names.count(n) > 1}
    if dup:
        raise SnapfitError(f"channel(s) {sorted(dup)} mapped twice", name)
    for s in m.streams:
        if s.stamp not in ("header", "log") or s.encoding not in ("cdr", "json"):
            raise SnapfitError(
                f"stream {s.name!r}: stamp must be header|log, encoding cdr|json", name
            )
    for ch, c in m.channel_info.items():
        if c.modality not in MODALITIES:
            raise SnapfitError(f"channel {ch!r}: unknown modality {c.modality!r}", name)
    return m


def load_mapping(name_or_path: str | Path) -> Mapping:
    """A shipped mapping by name (``paper_fr3``) or a YAML file path (the Python API)."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise SnapfitError("mapping file not found", path)
        source, label = path.read_text(), str(path)
    else:
        res = resources.files("snapfit.conf").joinpath("mapping", f"{text}.yaml")
        if not res.is_file():
            shipped = sorted(
                p.name.removesuffix(".yaml")
                for p in resources.files("snapfit.conf").joinpath("mapping").iterdir()
                if p.name.endswith(".yaml")
            )
            raise SnapfitError(f"no mapping named {text!r}; shipped: {shipped} (or give a file)")
        source, label = res.read_text(), f"conf/mapping/{text}.yaml"
    try:
        raw = yaml.safe_load(source)
    except yaml.YAMLError as e:
        raise SnapfitError(f"not valid YAML ({e.__class__.__name__})", label) from None
    if not isinstance(raw, dict):
        raise SnapfitError("a mapping must be a YAML mapping", label)
    return parse_mapping(raw, label)


def mapping_from_cfg(cfg: Any) -> Mapping:
    """The command's mapping: ``mapping_file=FILE`` if given, else the ``mapping`` group."""
    if cfg.get("mapping_file"):
        return load_mapping(cfg.mapping_file)
    from omegaconf import OmegaConf

    raw = OmegaConf.to_container(cfg.mapping, resolve=True)
    return parse_mapping(raw, f"mapping {raw.get('name', '?')}")
