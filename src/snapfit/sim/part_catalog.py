"""The parts catalog (``conf/part/<name>.yaml``) -> ``PartSpec``: the keys a part may
have, and the values derived from its blocks (clearance and capture from ``geometry``,
the break force from ``lip``, the pads from ``pad``). The snap law is ``sim/parts.py``."""

from __future__ import annotations

import math
from functools import cache
from typing import Any

from snapfit.errors import SnapfitError
from snapfit.sim.backface import crest_mm, face_problem
from snapfit.sim.beamclick import beam_from_dict
from snapfit.sim.pad import Pad, pad_from_dict
from snapfit.sim.parts import END_TYPES, Latch, PartSpec
from snapfit.sim.robots import load_catalog_entry

PARTS = ("marker_cap", "highlighter_cap", "bottle_lid", "usb_c", "lens_frame", "estop_button",
         "cantilever_custom", "annular_custom", "torsional_custom",
         "battery_cover_2latch", "bezel_4latch", "connector_secondary_lock")  # fmt: skip


@cache
def load_part(name: str) -> PartSpec:
    return part_from_dict(load_catalog_entry("part", name, PARTS))


KEYS = {"name", "taxonomy", "mass_kg", "mate_mass_kg", "latches", "friction", "end", "seat_mm",
        "capture_mm", "chamfer_stiffness_N_m", "break_N", "modes", "clearance_mm", "geometry",
        "lip", "pad"}  # fmt: skip
GEOMETRY_KEYS = {"diameter_mm", "bore_mm", "chamfer_deg", "mu", "thickness_mm"}
LIP_KEYS = {"strength_MPa", "width_mm", "thickness_mm", "length_mm"}


def lip_break_N(lip: dict[str, float]) -> float:
    """Break force of a latch lip loaded at its tip: a cantilever of width b, thickness h,
    length L breaks when the root stress 6 F L / (b h^2) reaches the strength."""
    b, h, ln = (lip[k] * 1e-3 for k in ("width_mm", "thickness_mm", "length_mm"))
    return lip["strength_MPa"] * 1e6 * b * h * h / (6.0 * ln)


def _geometry(c: dict[str, Any], lead_in_mm: float) -> tuple[dict[str, float], float, float]:
    """(geometry, clearance_mm, capture_mm) of a part with a ``geometry`` block."""
    g = {k: float(v) for k, v in c["geometry"].items()}
    unknown = set(g) - GEOMETRY_KEYS
    if unknown or len(g) != len(GEOMETRY_KEYS):
        raise SnapfitError(
            f"part {c.get('name')}: geometry needs exactly {sorted(GEOMETRY_KEYS)}"
            + (f"; unknown: {sorted(unknown)}" if unknown else "")
        )
    for k in ("capture_mm", "clearance_mm"):
        if c.get(k) is not None:
            raise SnapfitError(f"part {c.get('name')}: {k} follows from geometry; do not set it")
    if min(g.values()) < 0 or g["diameter_mm"] <= 0 or g["thickness_mm"] <= 0:
        raise SnapfitError(f"part {c.get('name')}: geometry values must be positive, got {g}")
    clearance = 0.5 * (g["bore_mm"] - g["diameter_mm"])
    if clearance < 0 or not 0 < g["chamfer_deg"] < 90:
        raise SnapfitError(f"part {c.get('name')}: needs bore >= diameter, 0 < chamfer_deg < 90")
    capture = clearance + lead_in_mm * math.tan(math.radians(g["chamfer_deg"]))
    return g, clearance, capture


FACE_KEYS = ("front_deg", "back_deg", "lip_radius_mm")


def _back_face(c: dict[str, Any], kw: dict[str, Any]) -> None:
    """A latch with a back face (sim/backface.py): its drop (the crest's travel) and its
    pull-in (the crest's end to the part's seat) follow from the faces, the lip's edge
    radius and the seat; they are filled in here (a value given must agree)."""
    name = c.get("name")
    given = [k for k in FACE_KEYS if kw.get(k) is not None]
    if not given:
        if kw.get("pull_mm") is not None:
            raise SnapfitError(f"part {name}: pull_mm belongs to a latch with a back face only")
        return
    if len(given) != len(FACE_KEYS):
        raise SnapfitError(f"part {name}: a latch with a back face needs all of {list(FACE_KEYS)}")
    if c.get("geometry") is None:
        raise SnapfitError(f"part {name}: a latch with a back face needs the geometry block's mu")
    a, b, r = (float(kw[k]) for k in FACE_KEYS)
    if why := face_problem(a, b, float(c["geometry"]["mu"])):
        raise SnapfitError(f"part {name}: latch back face: {why}")
    if r <= 0:
        raise SnapfitError(f"part {name}: latch lip_radius_mm must be > 0, got {r}")
    drop = crest_mm(a, b, r)
    pull = float(c["seat_mm"]) - (float(kw["start_mm"]) + float(kw["engage_mm"]) + drop)
    if pull <= 0:
        raise SnapfitError(
            f"part {name}: the latch's crest ends at {float(c['seat_mm']) - pull:.3f} mm, "
            f"not before the seat_mm {c['seat_mm']}: no back face left to pull it in"
        )
    for k, v in (("drop_mm", drop), ("pull_mm", pull)):
        if kw.get(k) is not None and not math.isclose(float(kw[k]), v, abs_tol=1e-9):
            raise SnapfitError(
                f"part {name}: a back-face latch's {k} follows from its faces ({v:.4f} mm); "
                "do not set it"
            )
        kw[k] = v
    kw.update(front_deg=a, back_deg=b, lip_radius_mm=r)


def _latch(c: dict[str, Any], la: dict[str, Any]) -> Latch:
    part = c.get("name")
    kw = dict(la)
    if unknown := set(kw) - set(Latch.__dataclass_fields__):
        raise SnapfitError(f"part {part}: latch has unknown key(s) {sorted(unknown)}")
    _back_face(c, kw)
    if kw.get("at_mm") is not None:
        at = tuple(float(v) for v in kw["at_mm"])
        if len(at) != 2:
            raise SnapfitError(f"part {part}: a latch's at_mm is (x, y) in mm, got {kw['at_mm']}")
        kw["at_mm"] = at
    if kw.get("beam") is not None:
        try:
            kw["beam"] = beam_from_dict(dict(kw["beam"]))
        except ValueError as e:
            raise SnapfitError(f"part {part}: latch {kw.get('name', '')!r}: {e}") from None
    return Latch(**kw)


def part_from_dict(c: dict[str, Any]) -> PartSpec:
    unknown = set(c) - KEYS
    if unknown:
        raise SnapfitError(
            f"part {c.get('name')}: unknown key(s) {sorted(unknown)}; known: {sorted(KEYS)}"
        )
    end = dict(c["end"])
    if end.get("type") not in END_TYPES:
        raise SnapfitError(f"part {c.get('name')}: end.type must be one of {END_TYPES}")
    latches = tuple(_latch(c, la) for la in c["latches"])
    if not latches:
        raise SnapfitError(f"part {c.get('name')}: needs at least one latch")
    geometry, clearance, capture = None, c.get("clearance_mm"), c.get("capture_mm")
    if c.get("geometry") is not None:
        geometry, clearance, capture = _geometry(c, latches[0].start_mm)
    if capture is None:
        raise SnapfitError(f"part {c.get('name')}: needs capture_mm or a geometry block")
    brk = c.get("break_N")
    if c.get("lip") is not None:
        lip = {k: float(v) for k, v in c["lip"].items()}
        if set(lip) != LIP_KEYS:
            raise SnapfitError(f"part {c.get('name')}: lip needs exactly {sorted(LIP_KEYS)}")
        if min(lip.values()) <= 0:
            raise SnapfitError(f"part {c.get('name')}: lip values must be > 0, got {lip}")
        if brk is None:  # a break_N given (e.g. part.break_N=30) overrides the derivation
            brk = lip_break_N(lip)
    if brk is None:
        raise SnapfitError(f"part {c.get('name')}: needs break_N or a lip block")
    if float(brk) <= 0:
        raise SnapfitError(f"part {c.get('name')}: break_N must be > 0, got {brk}")
    return PartSpec(
        name=str(c["name"]),
        taxonomy=dict(c["taxonomy"]),
        mass_kg=float(c["mass_kg"]),
        mate_mass_kg=float(c["mate_mass_kg"]),
        latches=latches,
        friction={k: float(v) for k, v in c["friction"].items()},
        end={k: (v if k == "type" else float(v)) for k, v in end.items()},
        seat_mm=float(c["seat_mm"]),
        capture_mm=float(capture),
        chamfer_stiffness_N_m=float(c.get("chamfer_stiffness_N_m", 0.0)),
        break_N=float(brk),
        modes=tuple(tuple(float(x) for x in m) for m in c["modes"]),
        clearance_mm=None if clearance is None else float(clearance),
        geometry=geometry,
        pad=None if c.get("pad") is None else pad_from_dict(str(c["name"]), c["pad"]),
    )


def part_from_record(d: dict[str, Any]) -> PartSpec:
    """A PartSpec from its own ``dataclasses.asdict`` record (e.g. a summary.json's
    ``part_spec``): the derived values as they were, nothing re-derived."""
    kw = dict(d)
    kw["latches"] = tuple(_latch(d, la) for la in d["latches"])
    kw["modes"] = tuple(tuple(m) for m in d["modes"])
    kw["pad"] = None if d.get("pad") is None else Pad(**d["pad"])
    return PartSpec(**kw)
