"""Structured configs: dataclasses as hydra/OmegaConf schemas, and the checks on them.

Hydra checks a value's type when it merges an override into a typed node. What it does
not check, ``check`` does right after composing (``snapfit.app`` runs it before any work):
keys a typed node does not declare (hydra's ``+key=`` slips them in) and each dataclass's
``__post_init__`` range checks. ``from_node`` builds one dataclass from a config node or a
plain dict the same way, for Python callers.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, MissingMandatoryValue, OmegaConfBaseException

from snapfit.errors import SnapfitError

T = TypeVar("T")


def _schema(node: Any) -> type | None:
    t = OmegaConf.get_type(node) if isinstance(node, DictConfig) else None
    return t if t is not None and dataclasses.is_dataclass(t) else None


def _where(prefix: str, key: Any) -> str:
    return f"{prefix}.{key}" if prefix else str(key)


def _unknown_keys(node: DictConfig, prefix: str) -> None:
    t = _schema(node)
    if t is not None:
        known = {f.name for f in dataclasses.fields(t)}
        extra = sorted(str(k) for k in node if k not in known)
        if extra:
            raise SnapfitError(
                f"unknown key {_where(prefix, extra[0])!r} (known: {', '.join(sorted(known))})"
            )
    for k in node:
        child = node._get_node(k)
        if isinstance(child, DictConfig) and not child._is_none():
            _unknown_keys(child, _where(prefix, k))
        elif isinstance(child, ListConfig) and not child._is_none():
            for i in range(len(child)):
                item = child._get_node(i)
                if isinstance(item, DictConfig) and not item._is_none():
                    _unknown_keys(item, f"{_where(prefix, k)}[{i}]")


def _ranges(node: DictConfig, prefix: str) -> None:
    """Instantiate every typed node (its ``__post_init__`` checks ranges), deepest first;
    a node still holding a required ``???`` is left to the command's own message."""
    for k in node:
        child = node._get_node(k)
        if isinstance(child, DictConfig) and not child._is_none():
            _ranges(child, _where(prefix, k))
    if _schema(node) is None:
        return
    try:
        OmegaConf.to_object(node)
    except MissingMandatoryValue:
        pass
    except (ValueError, TypeError) as e:  # SnapfitError included: raised by __post_init__
        raise SnapfitError(str(e).splitlines()[0]) from None


def check(cfg: DictConfig) -> None:
    """Unknown keys and out-of-range values of a composed config -> SnapfitError."""
    task = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
    top = _schema(cfg)
    if top is not None:  # masked_copy drops the primary schema: put it back
        try:
            task = OmegaConf.merge(OmegaConf.structured(top), task)
        except OmegaConfBaseException as e:
            raise SnapfitError(str(e).splitlines()[0]) from None
    _unknown_keys(task, "")
    _ranges(task, "")


def from_node(cls: type[T], node: Any, what: str) -> T:
    """``cls`` from a config node or dict: types, unknown keys and ranges checked."""
    try:
        merged = OmegaConf.merge(OmegaConf.structured(cls), node or {})
        return OmegaConf.to_object(merged)  # type: ignore[return-value]
    except SnapfitError:
        raise
    except ConfigKeyError:  # a key the dataclass does not declare
        known = sorted(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
        extra = sorted(set(node or {}) - set(known))
        raise SnapfitError(f"unknown {what} keys {extra} (known: {known})") from None
    except OmegaConfBaseException as e:
        key = getattr(e, "full_key", None) or ""
        msg = str(e).splitlines()[0]
        raise SnapfitError(f"bad {what} config{f' key {key!r}' if key else ''}: {msg}") from None
    except (ValueError, TypeError) as e:
        raise SnapfitError(f"bad {what} config: {e}") from None
