"""Summaries and tables of closed-loop jobs, with the paper's numbers beside ours.

One definition of every column: ``summarise`` builds a job's summary from its per-trial
rows, and a sweep's table is rebuilt from those rows (``snapfit.closedloop.app``).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from snapfit.closedloop.config import CONTROLLERS
from snapfit.dataset.atomic import write_text_atomic
from snapfit.markdown import table_lines
from snapfit.paper import paper_tables


def _paper_scheme(s: dict[str, Any]) -> tuple[str, str]:
    """(success, F_max) of the paper's insertion-scheme table; it has the lens frame only."""
    table = paper_tables()["insertion_schemes"]
    row = table["rows"].get(s["controller"]) if s["part"] == table["part"] else None
    return (row["success"], row["F_max_N"]) if row else ("-", "-")


def _ms(xs: list[float | None]) -> tuple[float, float, int]:
    v = np.array([x for x in xs if x is not None], float)
    if v.size == 0:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std()), int(v.size)


def _pct(xs: list[float | None], q: float) -> float:
    v = [x for x in xs if x is not None]
    return float(np.percentile(v, q)) if v else float("nan")


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    ok = sum(r["success"] for r in rows)
    f = _ms([r["F_max_N"] for r in rows])
    f_pre = _ms([r["F_pre_snap_N"] for r in rows])
    f_post = _ms([r["F_post_snap_N"] for r in rows])
    f_ok = _ms([r["F_max_N"] for r in rows if r["success"]])
    lat = _ms([r["latency_ms"] for r in rows])
    sync = _ms([r["eps_sync_mm"] for r in rows])
    dec = _ms([r["eps_dec_mm"] for r in rows])
    outcomes: dict[str, int] = {}
    verdicts: dict[str, int] = {}  # the assembly verdicts (sim/latches.py; issue 16)
    jams: dict[str, int] = {}  # why: rim (outside the capture), chamfer, wedged
    for r in rows:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
        if r["outcome"] == "jam":
            why = r.get("jam") or "?"
            jams[why] = jams.get(why, 0) + 1
        v = r.get("verdict") or "-"
        verdicts[v] = verdicts.get(v, 0) + 1
    sim = sum(r["sim_s"] for r in rows)
    wall = sum(r["wall_s"] for r in rows)
    r0 = rows[0]
    return {
        "part": r0["part"],
        "controller": r0["controller"],
        "detector": r0["detector"],
        "detector_threshold": r0.get("detector_threshold"),
        "vic_schedule": r0["vic_schedule"],
        "overtravel_mm": r0.get("overtravel_mm", float("nan")),
        "trials": n,
        "successes": ok,
        "outcomes": outcomes,
        "jam_reasons": jams,
        "verdicts": verdicts,
        "F_max_mean_N": f[0],
        "F_max_std_N": f[1],
        "F_pre_snap_mean_N": f_pre[0],
        "F_post_snap_mean_N": f_post[0],
        "F_max_success_mean_N": f_ok[0],
        # the peak force on the lead-in (the chamfer centring the part), worst trial
        "F_chamfer_max_N": max((r.get("F_chamfer_N") or 0.0) for r in rows),
        "F_max_success_std_N": f_ok[1],
        "detected": sum(r["detected"] for r in rows),
        "latency_mean_ms": lat[0],  # from the end of the latch drop
        "latency_std_ms": lat[1],
        # from the label onset (issue 19): median and 95th percentile over detected trials
        "latency_median_ms": _pct([r.get("latency_onset_ms") for r in rows], 50),
        "latency_p95_ms": _pct([r.get("latency_onset_ms") for r in rows], 95),
        "latency_drop_median_ms": _pct([r["latency_ms"] for r in rows], 50),
        "false_triggers": sum(r["false_triggers"] for r in rows),
        "repeat_alarms": sum(r.get("repeat_alarms", 0) for r in rows),
        "alarms_outside_gate": sum(r.get("alarms_outside_gate", 0) for r in rows),
        "eps_sync_mean_mm": sync[0],
        "eps_sync_std_mm": sync[1],
        "eps_dec_mean_mm": dec[0],
        "eps_dec_std_mm": dec[1],
        "sim_s": sim,
        "wall_s": wall,
        "rtf": sim / wall if wall else float("nan"),
        "det_step_p99_ms": max(r["det_step_p99_ms"] for r in rows),
    }


TABLE_COLS = (
    "controller",
    "detector",
    "schedule",
    "overtravel (mm)",
    "success",
    "paper success",
    "F_max (N)",
    "paper F_max (N)",
    "F pre/post snap (N)",
    "outcomes",
    "verdicts",
    "detected",
    "latency from onset p50/p95 (ms)",
    "latency from drop end (ms)",
    "false triggers",
    "eps_sync (mm)",
    "eps_dec (mm)",
    "RTF",
)


def _pm(m: float, s: float, fmt: str = ".1f") -> str:
    return "n/a" if not np.isfinite(m) else f"{m:{fmt}} +- {s:{fmt}}"


def _p50_95(s: dict[str, Any]) -> str:
    m, p = s.get("latency_median_ms", float("nan")), s.get("latency_p95_ms", float("nan"))
    return "n/a" if not np.isfinite(m) else f"{m:.0f} / {p:.0f}"


def _row_order(s: dict[str, Any]) -> tuple:
    return (
        s["overtravel_mm"],
        CONTROLLERS.index(s["controller"]),
        s["detector"],
        s["vic_schedule"],
    )


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def sweep_labels(configs: list[dict[str, Any]]) -> list[str]:
    """Per job, the config values that differ between a sweep's jobs ("seed=1
    controller.k_trans=100000"), so that its table rows say which job they are. The
    controller's and detector's own settings are left to their columns when those are
    swept (a controller's gains change with its name), and the part's constants to the
    part (they change with it)."""
    flat = [_flat(c) for c in configs]
    keys = sorted(set().union(*flat)) if flat else []

    def varies(k: str) -> bool:
        return len({repr(f.get(k)) for f in flat}) > 1

    skip = ["part_spec."]
    for group, name in (("controller.", "controller.name"), ("detector.", "detector.label")):
        if varies(name):
            skip.append(group)
    shown = [k for k in keys if varies(k) and not k.startswith(tuple(skip))]
    return [" ".join(f"{k}={f.get(k)}" for k in shown) for f in flat]


def table_rows(summaries: list[dict[str, Any]]) -> list[dict[str, str]]:
    rows = []
    for s in sorted(summaries, key=_row_order):  # stable: a sweep's jobs in their order
        paper = _paper_scheme(s)
        n, ok = s["trials"], s["successes"]
        rows.append(
            {
                "sweep": s.get("sweep", ""),
                "controller": s["controller"],
                "detector": s["detector"],
                "schedule": s["vic_schedule"] if s["controller"] == "vic" else "-",
                "overtravel (mm)": f"{s['overtravel_mm']:g}",
                "success": f"{ok}/{n} ({100 * ok / n:.0f}%)",
                "paper success": paper[0],
                "F_max (N)": _pm(s["F_max_mean_N"], s["F_max_std_N"]),
                "paper F_max (N)": paper[1],
                "F pre/post snap (N)": f"{s['F_pre_snap_mean_N']:.1f} / "
                f"{s['F_post_snap_mean_N']:.1f}",
                "outcomes": " ".join(f"{k}:{v}" for k, v in sorted(s["outcomes"].items())),
                "verdicts": " ".join(
                    f"{k}:{v}" for k, v in sorted((s.get("verdicts") or {"-": s["trials"]}).items())
                ),
                "detected": f"{s['detected']}/{n}",
                "latency from onset p50/p95 (ms)": _p50_95(s),
                "latency from drop end (ms)": _pm(s["latency_mean_ms"], s["latency_std_ms"], ".0f"),
                "false triggers": str(s["false_triggers"])
                + (f" (+{s['repeat_alarms']} repeats)" if s.get("repeat_alarms") else ""),
                "eps_sync (mm)": _pm(s["eps_sync_mean_mm"], s["eps_sync_std_mm"]),
                "eps_dec (mm)": _pm(s["eps_dec_mean_mm"], s["eps_dec_std_mm"]),
                "RTF": f"{s['rtf']:.1f}x",
            }
        )
    return rows


def _pairing(s: dict[str, Any]) -> tuple:
    """What a scheme's row shares with the fixed-impedance row it is compared with: the
    same part, seed (so the same perception draws), perception error and overtravel."""
    return (s["part"], s.get("seed"), s.get("misalignment_sd_mm"), s["overtravel_mm"])


def write_table(out: Path, summaries: list[dict[str, Any]]) -> Path:
    rows = table_rows(summaries)
    part = summaries[0]["part"]
    n = sorted({s["trials"] for s in summaries})
    n = [n[0], n[-1]] if len(n) > 1 else n
    ds = paper_tables()["ds_tracking"]["rows"]["ds"]
    head = (
        f"# Insertion schemes on {part} ({'-'.join(map(str, n))} trials per row)\n\n"
        "Paper columns: Table 'Ablation on insertion scheme' (lens-frame only). "
        f"Paper DS table: eps_sync {ds['eps_sync_mm']} mm, "
        f"eps_dec {ds['eps_dec_mm']} mm.\n\n"
    )
    # a sweep's rows say which job they are (sweep_labels), single jobs need no such column
    cols = (("sweep",) if any(r["sweep"] for r in rows) else ()) + TABLE_COLS
    md = "\n".join(table_lines(cols, ([r[c] for c in cols] for r in rows))) + "\n"
    # F_max change relative to fixed impedance on the same trials (the paper's ~30% claim):
    # the impedance job of the same seed, perception error and overtravel
    base = {_pairing(s): s for s in summaries if s["controller"] == "impedance"}
    many = len({s["overtravel_mm"] for s in summaries}) > 1
    seeds = len({s.get("seed") for s in summaries}) > 1
    lines = []
    for s in sorted(summaries, key=_row_order):
        ref = base.get(_pairing(s))
        b = ref["F_max_mean_N"] if ref else float("nan")
        b_ok = ref.get("F_max_success_mean_N", float("nan")) if ref else float("nan")
        if s["controller"] == "impedance" or not np.isfinite(b) or b <= 0:
            continue
        name = f"{s['controller']}/{s['detector']}"
        name += f" ({s['vic_schedule']})" if s["controller"] == "vic" else ""
        name += f", overtravel {s['overtravel_mm']:g} mm" if many else ""
        name += f", seed {s['seed']}" if seeds else ""
        if s["successes"] == 0 and s["F_max_mean_N"] == 0.0:
            lines.append(f"- {name}: no insertion (every trial halted before contact)")
            continue
        line = f"- {name}: F_max {100 * (s['F_max_mean_N'] / b - 1):+.0f}% vs fixed impedance"
        ok = s.get("F_max_success_mean_N", float("nan"))
        if np.isfinite(ok) and np.isfinite(b_ok):
            line += (
                f"; successful trials only {ok:.1f} +- {s['F_max_success_std_N']:.1f} N vs "
                f"{b_ok:.1f} N ({100 * (ok / b_ok - 1):+.0f}%)"
            )
        lines.append(line)
    md += "\n" + "\n".join(lines) + "\n" if lines else ""
    write_text_atomic(out / "table.md", head + md)
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=list(cols))
    wr.writeheader()
    wr.writerows({c: r[c] for c in cols} for r in rows)
    write_text_atomic(out / "table.csv", buf.getvalue())
    return out / "table.md"
