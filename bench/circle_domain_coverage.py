#!/usr/bin/env python3
"""Coverage of the circle-domain error estimate on exact domains (issue #9 item 4): runs
bench_circle_domain_coverage (or reads its JSON) and prints the markdown tables of bench/RESULTS.md.

Criterion (tests/test_circle_domain_estimate.cpp, docs/estimate-validation.md): errors below the floor
1e-6 are not told apart; an invariant is covered if true error <= max(estimate, floor) and overstated if
estimate > 10 * max(true error, floor). "max over" = the largest estimate / max(true error, floor); "ratio" =
estimate / true error over the invariants whose true error is above the floor. With --third, the observed order
log2(e_h / e_{h/2}) and the decay ratio rho = e_{h/2} / e_h (both levels pairs) are summarised too.

Usage: bench/circle_domain_coverage.py BUILD [--set test|heldout|fresh|all] [--third] [--json OUT.json] [--from IN.json]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from collections import OrderedDict

FLOOR = 1e-6


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


class Tally:
    def __init__(self):
        self.total = self.covered = self.overstated = self.below = 0
        self.ratios, self.over = [], []

    def add(self, true_error, estimate):
        self.total += 1
        self.covered += true_error <= max(estimate, FLOOR)
        self.overstated += estimate > 10 * max(true_error, FLOOR)
        self.below += true_error < FLOOR
        self.over.append(estimate / max(true_error, FLOOR))
        if true_error >= FLOOR:
            self.ratios.append(estimate / true_error)

    def cells(self):
        r = ("%.2f / %.2f / %.2f" % (min(self.ratios), statistics.median(self.ratios), max(self.ratios))
             if self.ratios else "at floor")
        return ["%d/%d" % (self.covered, self.total), "%.1f %%" % (100.0 * self.covered / self.total),
                str(self.overstated), "%.2g" % max(self.over), str(self.below), r]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build", nargs="?")
    ap.add_argument("--set", default="all")
    ap.add_argument("--third", action="store_true", help="also solve on the second subdivision (observed orders)")
    ap.add_argument("--json", help="write the harness output here")
    ap.add_argument("--from", dest="src", help="read a harness output instead of running it")
    a = ap.parse_args()
    if a.src:
        doc = json.load(open(a.src))
    else:
        if not a.build:
            ap.error("BUILD or --from is required")
        cmd = [os.path.join(a.build, "bench", "bench_circle_domain_coverage"), "--set", a.set]
        if a.third:
            cmd.append("--third")
        doc = json.loads(subprocess.run(cmd, check=True, stdout=subprocess.PIPE).stdout)
        if a.json:
            json.dump(doc, open(a.json, "w"))
    failed = [c for c in doc["cases"] if "error" in c]
    for c in failed:
        print("failed: %s / %s / %s loops / n = %s: %s" % (c["family"], c["surface"], c["loops"], c["n"], c["error"]),
              file=sys.stderr)
    cases = [c for c in doc["cases"] if "error" not in c]
    for s in OrderedDict.fromkeys(c["set"] for c in cases):
        sc = [c for c in cases if c["set"] == s]
        kinds, sizes, loops, allT = OrderedDict(), OrderedDict(), OrderedDict(), Tally()
        rho, orders = [], []
        cpu = sum(c["cpu_s"] for c in sc)
        for c in sc:
            for v in c["invariants"]:
                t, u = abs(v["coarse"] - v["exact"]), v["uncertainty"]
                for tally in (kinds.setdefault((c["family"], c["surface"]), Tally()),
                              sizes.setdefault(c["n"], Tally()), loops.setdefault(c["loops"], Tally()), allT):
                    tally.add(t, u)
                e = [v["coarse"] - v["exact"], v["fine"] - v["exact"]]
                if "finer" in v:
                    e.append(v["finer"] - v["exact"])
                for x, y in zip(e, e[1:]):
                    if abs(x) > FLOOR:
                        rho.append(y / x)
                        if y != 0:
                            orders.append(math.log2(abs(x) / abs(y)))
        ns = sorted(sizes)
        nl = sorted(loops)
        print("\n### Set `%s`: %d cases (%s loops; n = %s vertices), %d invariants, %.1f CPU s for the two solves\n"
              % (s, len(sc), ", ".join(map(str, nl)), ", ".join(map(str, ns)), allT.total, cpu))
        head = ["covered", "%", "overstated > 10x", "max estimate / max(true, floor)", "below floor",
                "ratio min / median / max"]
        print("| planar map | surface | " + " | ".join(head) + " |")
        print("|---|---|" + "---:|" * len(head))
        for (fam, surf), t in kinds.items():
            print("| %s | %s | %s |" % (fam, surf, " | ".join(t.cells())))
        for n, t in sorted(sizes.items()):
            print("| all, n = %d | | %s |" % (n, " | ".join(t.cells())))
        for l, t in sorted(loops.items()):
            print("| all, %d loops | | %s |" % (l, " | ".join(t.cells())))
        print("| **all** | | %s |" % " | ".join("**%s**" % x for x in allT.cells()))
        hk, hall, refs = OrderedDict(), Tally(), []
        for c in sc:
            for h in c.get("hyperbolic_lengths", []):
                t = abs(h["value"] - h["exact"])
                refs.append(h["exact_uncertainty"])
                for tally in (hk.setdefault((c["family"], c["surface"]), Tally()), hall):
                    tally.add(t, h["uncertainty"])
        if hall.total:
            print("\nHyperbolic boundary lengths (`hyperbolic_length_uncertainty`, the same criterion) against the "
                  "smooth domain's, extrapolated from 1 200 / 4 800 / 19 200 vertices (reference error <= %.1g):\n"
                  % max(refs))
            print("| planar map | surface | " + " | ".join(head) + " |")
            print("|---|---|" + "---:|" * len(head))
            for (fam, surf), t in hk.items():
                print("| %s | %s | %s |" % (fam, surf, " | ".join(t.cells())))
            print("| **all** | | %s |" % " | ".join("**%s**" % x for x in hall.cells()))
        if rho:
            g = sorted(abs(1 - r) for r in rho)
            print("\nDecay of the true error over %d pairs (h, h/2)%s above the floor: |1 − ρ| quantiles 5 %% %.3f, "
                  "median %.3f, 95 %% %.3f, 99 %% %.3f; observed order q10 / q25 / median / q75 / q90 = "
                  "%.2f / %.2f / %.2f / %.2f / %.2f" %
                  (len(rho), " and (h/2, h/4)" if a.third else "", quantile(g, 0.05), quantile(g, 0.5),
                   quantile(g, 0.95), quantile(g, 0.99), quantile(orders, 0.1), quantile(orders, 0.25),
                   quantile(orders, 0.5), quantile(orders, 0.75), quantile(orders, 0.9)))


if __name__ == "__main__":
    main()
