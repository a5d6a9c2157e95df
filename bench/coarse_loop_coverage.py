#!/usr/bin/env python3
"""Coverage of the hyperbolic-length uncertainty of coarse loops (issue #21 item 2): runs bench_coarse_loop_coverage
(or reads its JSON) and prints the tables of bench/RESULTS.md and docs/estimate-validation.md.

A loop is covered when |coarse - reference| <= uncertainty + reference_uncertainty (the reference's own error is
given the benefit of the doubt; it is <= 3 % of every true error on the validated sets, printed below); overstatement =
uncertainty / |coarse - reference|. Rules compared (all from the ingredients the harness records):
  library        the uncertainty the build that ran the harness reports (computeCircleDomain with the estimate)
  raw            Richardson between the mesh and the estimate's fine mesh, order 1.5, no widening
  x3 own loop    raw widened 3x for loops under 40 vertices (the session-7 rule)
  x3 domain      raw widened 3x for every loop of a domain with a loop under 40 vertices (the rule since session 8)
The observed order log2(|fine - coarse| / |finer - fine|) is summarised per size band.

Usage: bench/coarse_loop_coverage.py BUILD [--set design|heldout|stress] [--count N] [--json OUT.json]
       bench/coarse_loop_coverage.py --from IN.json [IN2.json ...]
Output: markdown on stdout; with --summary FILE a machine-readable summary (JSON).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys

ORDER = 1.5
SIZE_BANDS = [(10, 19), (20, 29), (30, 39), (40, 10 ** 9)]


def richardson_coarse_error(coarse, fine, order=ORDER):
    two_p = 2.0 ** order
    return abs(fine - coarse) * two_p / (two_p - 1)


def rules():
    raw = lambda l: richardson_coarse_error(l["coarse"], l["fine"])
    return {
        "library": lambda l: l["uncertainty"],
        "raw": raw,
        "x3 own loop": lambda l: raw(l) * (3 if l["vertices"] < 40 else 1),
        "x3 domain": lambda l: raw(l) * (3 if l["domain_min_vertices"] < 40 else 1),
    }


def loops_of(docs):
    for doc in docs:
        for d in doc["domains"]:
            if "error" in d:
                print("failed: %s domain %d: %s" % (doc["set"], d["index"], d["error"]), file=sys.stderr)
                continue
            for k in d["kinds"]:
                smallest = min(l["vertices"] for l in k["loops"])
                for l in k["loops"]:
                    yield dict(l, set="%s (seed %d)" % (doc["set"], doc["seed"]), domain=d["index"],
                               n_loops=d["loops"], kind=k["kind"], domain_min_vertices=smallest)


class Tally:
    def __init__(self):
        self.n = self.covered = self.over10 = 0
        self.ratios = []

    def add(self, loop, u):
        err = abs(loop["coarse"] - loop["reference"])
        self.n += 1
        self.covered += err <= u + loop["reference_uncertainty"]
        self.ratios.append(u / err if err > 0 else math.inf)
        self.over10 += u > 10 * err

    def summary(self):
        r = sorted(self.ratios)
        return {"loops": self.n, "covered": self.covered, "coverage": self.covered / self.n if self.n else None,
                "overstated_10x": self.over10, "ratio_min": r[0] if r else None,
                "ratio_median": statistics.median(r) if r else None, "ratio_max": r[-1] if r else None}


def band_name(lo, hi):
    if hi < 10 ** 9:
        return "%d-%d" % (lo, hi)
    return ">= %d" % lo if lo > 10 else "all"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build", nargs="?")
    ap.add_argument("--set", default="design")
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--json", help="write the harness output here")
    ap.add_argument("--from", dest="src", nargs="*", help="read harness outputs instead of running it")
    ap.add_argument("--summary", help="write the machine-readable summary here")
    a = ap.parse_args()
    if a.src:
        docs = [json.load(open(p)) for p in a.src]
    else:
        if not a.build:
            ap.error("BUILD or --from is required")
        cmd = [os.path.join(a.build, "bench", "bench_coarse_loop_coverage"), "--set", a.set, "--count", str(a.count)]
        docs = [json.loads(subprocess.run(cmd, check=True, stdout=subprocess.PIPE).stdout)]
        if a.json:
            json.dump(docs[0], open(a.json, "w"))
    loops = list(loops_of(docs))
    summary = {}
    for s in sorted({l["set"] for l in loops}):
        ls = [l for l in loops if l["set"] == s]
        summary[s] = {}
        print("\n### set %s: %d loops (%d domains x 3 kinds)\n" % (s, len(ls), len({l["domain"] for l in ls})))
        print("| rule | loops | vertices | covered | coverage | > 10x | ratio min / median / max |")
        print("|---|---|---|---|---|---|---|")
        for name, rule in rules().items():
            summary[s][name] = {}
            for lo, hi in SIZE_BANDS + [(10, 39), (10, 10 ** 9)]:
                t = Tally()
                for l in ls:
                    if lo <= l["vertices"] <= hi:
                        t.add(l, rule(l))
                if not t.n:
                    continue
                m = t.summary()
                summary[s][name][band_name(lo, hi)] = m
                print("| %s | %d | %s | %d | %.1f %% | %d | %.2f / %.2f / %.2f |" % (
                    name, m["loops"], band_name(lo, hi), m["covered"], 100 * m["coverage"], m["overstated_10x"],
                    m["ratio_min"], m["ratio_median"], m["ratio_max"]))
        print("\n| vertices | observed order min / median / max | reference error / true error (max) |")
        print("|---|---|---|")
        for lo, hi in SIZE_BANDS:
            b = [l for l in ls if lo <= l["vertices"] <= hi]
            orders = [math.log2(abs(l["fine"] - l["coarse"]) / abs(l["finer"] - l["fine"])) for l in b
                      if l["finer"] != l["fine"] and l["fine"] != l["coarse"]]
            rel = [l["reference_uncertainty"] / abs(l["coarse"] - l["reference"]) for l in b]
            if orders:
                print("| %s | %.2f / %.2f / %.2f | %.3f |" % (band_name(lo, hi), min(orders), statistics.median(orders),
                                                            max(orders), max(rel)))
        worst = sorted(ls, key=lambda l: l["uncertainty"] / abs(l["coarse"] - l["reference"]))[:5]
        print("\nleast covered (library): " + "; ".join(
            "domain %d %s %s n=%d err %.3g u %.3g" % (l["domain"], l["kind"], l["shape"], l["vertices"],
                                                        abs(l["coarse"] - l["reference"]), l["uncertainty"])
            for l in worst))
    if a.summary:
        json.dump(summary, open(a.summary, "w"), indent=1)


if __name__ == "__main__":
    main()
