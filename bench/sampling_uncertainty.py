#!/usr/bin/env python3
"""Validation of the sampling uncertainty (invariants/sampling_uncertainty.h, docs/sampling-uncertainty.md): runs
bench_sampling_uncertainty (or reads its JSON) and prints the coverage tables.

For each invariant of each case: the mesh's piecewise-linear value x_PL is only known to lie in its rigorous bracket
[lo, hi] (tori: the box's side; circle domains: the error estimate's x ± u, an estimate), so its distance to the exact smooth value x* lies in [d_min, d_max],
d_min = dist(x*, [lo, hi]), d_max = max(|lo - x*|, |hi - x*|). With s the sampling uncertainty:
  covered      s >= d_min (the smooth interval [lo - s, hi + s] of `--of smooth` contains x*),
  overstated   s > 10 max(d_max, floor) (s is more than 10x the distance, whatever x_PL is in the bracket),
floor = 1e-6 |x*| + 1e-9 (errors below it are not told apart). "needed" = d_min / (s / safety): the least safety
factor that would cover the case; the safety factor is chosen on the designed-on set as the smallest multiple of 0.1
that covers 97.5 % of its invariants (--derive).

Usage: bench/sampling_uncertainty.py BUILD [--set design|heldout|polygon|circle_domain|circle_domain_beyond|all] [--order 1|2] [--json OUT.json]
       [--from IN.json] [--derive]
"""
import argparse
import json
import math
import os
import subprocess
import sys
from collections import OrderedDict


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))] if v else float("nan")


def entries(case):
    """(invariant index, exact, reported, lo, hi, s, side) of the invariants the case validates (tori: Im tau, and Re
    tau where the exact Re tau is not a symmetry zero reproduced to rounding); side: the side(s) s widens (+1 above,
    -1 below, 0 both)."""
    out = []
    for i, x in enumerate(case["exact"]):
        if case["kind"] == "torus" and i == 0 and x == 0 and abs(case["reported"][0]) < 1e-12:
            continue  # Re tau of an untwisted torus of revolution: 0 by symmetry, reproduced to rounding
        b = case["bracket"]  # one [lo, hi], or one per invariant (tori: the box; circle domains: x ± u)
        lo, hi = (b[i] if isinstance(b[0], list) else b) if b is not None else (case["reported"][i],) * 2
        side = case["side"][i] if case.get("side") else 0
        out.append((i, x, case["reported"][i], lo, hi, case["uncertainty"][i], side))
    return out


def tally(cases, safety_override=None):
    rows = OrderedDict()
    needed = []
    for c in cases:
        if "error" in c:
            continue
        for i, x, rep, lo, hi, s, side in entries(c):
            floor = 1e-6 * max(abs(v) for v in c["exact"]) + 1e-9
            d_min = max(0.0, lo - x, x - hi)
            if (side > 0 and x < lo) or (side < 0 and x > hi):
                d_min = math.inf if d_min > floor else d_min  # beyond the side s does not widen
            d_max = max(abs(lo - x), abs(hi - x))
            raw = s / c["safety"]
            if safety_override is not None:
                s = raw * safety_override
            key = (c["set"], c["family"])
            t = rows.setdefault(key, {"n": 0, "covered": 0, "overstated": 0, "tight": 0, "over": []})
            t["n"] += 1
            t["covered"] += d_min <= max(s, floor)
            t["overstated"] += s > 10 * max(d_max, floor)
            t["tight"] += d_max <= max(2 * d_min, floor)
            t["over"].append(s / max(d_max, floor))
            if d_min > floor:
                needed.append(d_min / max(raw, 1e-300))
            else:
                needed.append(0.0)
    return rows, needed


def print_table(rows, title):
    print(f"\n{title}\n\n| set | family | invariants | covered | overstated > 10x | bracket tight | median s / d_max |"
          "\n|---|---|---:|---:|---:|---:|---:|")
    total = {"n": 0, "covered": 0, "overstated": 0, "tight": 0}
    for (s, fam), t in rows.items():
        for k in total:
            total[k] += t[k]
        print(f"| {s} | {fam} | {t['n']} | {t['covered']} | {t['overstated']} | {t['tight']} | "
              f"{quantile(t['over'], 0.5):.3g} |")
    n = max(total["n"], 1)
    print(f"| all | | {total['n']} | {total['covered']} ({100 * total['covered'] / n:.1f} %) | "
          f"{total['overstated']} ({100 * total['overstated'] / n:.1f} %) | {total['tight']} | |")
    return total


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("build", nargs="?", default="build")
    p.add_argument("--set", default="all")
    p.add_argument("--order", default="1")
    p.add_argument("--json")
    p.add_argument("--from", dest="source")
    p.add_argument("--derive", action="store_true", help="print the safety factor the designed-on set needs")
    args = p.parse_args()
    if args.source:
        doc = json.load(open(args.source))
    else:
        exe = os.path.join(args.build, "bench", "bench_sampling_uncertainty")
        doc = json.loads(subprocess.run([exe, "--set", args.set, "--order", args.order], check=True,
                                        capture_output=True, text=True).stdout)
    cases = doc["cases"]
    failed = [c for c in cases if "error" in c]
    for c in failed:
        print(f"failed: {c['set']} / {c['surface']} / {c['size']}: {c['error']}", file=sys.stderr)
    rows, _ = tally(cases)
    subdivision = [c for c in cases if "error" not in c and not c["set"].startswith("circle_domain")]
    safety = f"safety {subdivision[0]['safety']}" if subdivision else "circle domains: the second reading, safety 1"
    total = print_table(rows, f"Sampling uncertainty, P{doc['order']} pair ({safety})")
    ok = [c for c in cases if "error" not in c]
    module = sum(c["module_seconds"] for c in ok)
    extra = sum(c["sampling_seconds"] for c in ok)
    print(f"\ntime: modules {module:.2f} s, sampling uncertainty {extra:.2f} s ({100 * extra / max(module, 1e-9):.0f} % "
          f"of the modules' time), {len(ok)} cases, {len(failed)} failed")
    summary = {"order": doc["order"], "totals": total, "module_seconds": module, "sampling_seconds": extra,
               "by_family": {f"{s}/{fam}": {k: v for k, v in t.items() if k != "over"} for (s, fam), t in rows.items()}}
    if args.derive:
        design = [c for c in cases if c.get("set") == "design"]
        _, needed = tally(design)
        q = quantile(needed, 0.975)
        safety = math.ceil(q * 10) / 10
        print(f"\ndesigned-on set: needed factor median {quantile(needed, 0.5):.3g}, 95 % {quantile(needed, 0.95):.3g}, "
              f"97.5 % {q:.3g}, max {max(needed):.3g} -> safety {safety}")
        summary["derived_safety"] = safety
        for name in ("design", "heldout"):
            r, _ = tally([c for c in cases if c.get("set") == name], safety)
            print_table(r, f"with safety {safety}: {name}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "cases": cases}, f, indent=1)


if __name__ == "__main__":
    main()
