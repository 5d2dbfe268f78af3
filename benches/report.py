#!/usr/bin/env python3
"""Median and min–max of every criterion benchmark, as Markdown tables.

Criterion writes, per benchmark, ``target/criterion/<id>/new/estimates.json``
(the bootstrap estimates; ``median`` is the median of the per-iteration
times of the samples) and ``sample.json`` (per sample: iterations and total
time). This prints, per benchmark id, the median with its 95 % confidence
interval and the fastest and slowest sample (time per iteration), in the
unit that suits it, grouped by the first part of the id; with ``--ratio
A=B``, the ratio of two medians from the same run.

    python3 benches/report.py [--filter REGEX] [--ratio ID_A=ID_B ...] [--baseline NAME] [--json]

``--baseline NAME`` reads a run saved with criterion's ``--save-baseline
NAME`` instead of the latest one (``new``).

Standard library only; run it after ``cargo bench``.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Dict, List, Tuple

ROOT = Path(__file__).resolve().parent.parent / "target" / "criterion"


def load(baseline: str = "new") -> Dict[str, dict]:
    out: Dict[str, dict] = {}
    for bench in sorted(ROOT.glob(f"**/{baseline}/benchmark.json")):
        new = bench.parent
        meta = json.loads(bench.read_text())
        est = json.loads((new / "estimates.json").read_text())
        sample = json.loads((new / "sample.json").read_text())
        per_iter = [t / n for t, n in zip(sample["times"], sample["iters"])]
        out[meta["full_id"]] = {
            "median": est["median"]["point_estimate"],
            "median_lo": est["median"]["confidence_interval"]["lower_bound"],
            "median_hi": est["median"]["confidence_interval"]["upper_bound"],
            "min": min(per_iter),
            "max": max(per_iter),
            "samples": len(per_iter),
            "iterations": int(sum(sample["iters"])),
        }
    return out


def fmt(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def table(rows: List[Tuple[str, dict]]) -> str:
    lines = ["| benchmark | median | 95 % CI of the median | min – max (per sample) |", "|---|---|---|---|"]
    for name, r in rows:
        ci = f"{fmt(r['median_lo'])} – {fmt(r['median_hi'])}"
        lines.append(f"| `{name}` | **{fmt(r['median'])}** | {ci} | {fmt(r['min'])} – {fmt(r['max'])} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--filter", default="", help="regular expression on the benchmark id")
    ap.add_argument("--ratio", action="append", default=[], help="ID_A=ID_B: median of A over median of B")
    ap.add_argument("--baseline", default="new", help="criterion baseline to read (default: the latest run)")
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON instead")
    args = ap.parse_args()
    everything = load(args.baseline)
    data = {k: v for k, v in everything.items() if re.search(args.filter, k)}
    if not data:
        sys.exit(f"no criterion results matching {args.filter!r} under {ROOT}")
    if args.json:
        print(json.dumps(data, indent=1, sort_keys=True))
        return
    groups: Dict[str, List[Tuple[str, dict]]] = {}
    for name, r in data.items():
        groups.setdefault(name.split("/")[0], []).append((name, r))
    for g, rows in groups.items():
        print(f"\n### {g}\n")
        print(table(rows))
    for spec in args.ratio:
        a, b = spec.split("=")
        ra, rb = everything[a]["median"], everything[b]["median"]
        print(f"\n`{a}` / `{b}` = {fmt(ra)} / {fmt(rb)} = **{ra / rb:.2f}**")


if __name__ == "__main__":
    main()
