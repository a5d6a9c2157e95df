#!/usr/bin/env python3
"""Nothing moved beyond noise (issue #23): `conformod module MESH --json` (error estimate on) of this build against a
baseline build (main's) on every real scan of the sample data with n >= 3 boundary loops. Passes when

- the labelling is the same (each role on the loop of the same smallest input id),
- every invariant is within 2x the baseline's uncertainty of the baseline's value, and
- every loop's hyperbolic length (matched by its smallest input id) is within 2x the baseline's
  hyperbolic-length uncertainty of the baseline's length.

Usage: bench/circle_domain_unchanged.py BUILD --baseline CLI [--json OUT.json]
Prints one line per scan and quantity kind (largest |change| / uncertainty); exit status 1 if any check fails.
"""
import argparse
import json
import os
import subprocess
import sys

MESHES = ["multi4_face_mask_eyes_mouth_choi.obj", "multi4_face_alex_eyes_mouth_choi.obj", "multi6_chinese_lion_choi.obj",
          "multi11_beetle_bff.obj", "multi5_stanford_bunny_scan_gpp.off"]
FACTOR = 2.0


def module(cli, path):
    out = subprocess.run([cli, "module", path, "--json"], check=True, stdout=subprocess.PIPE).stdout
    return json.loads(out)


def compare(base, this):
    """(checks, failures): per quantity kind the largest |change| / uncertainty."""
    failures = []
    roles_b = [(c["role"], c["loop"]["min_vertex"]) for c in base["circles"]]
    roles_t = [(c["role"], c["loop"]["min_vertex"]) for c in this["circles"]]
    if roles_b != roles_t:
        failures.append("labelling %s -> %s" % (roles_b, roles_t))
    worst = {"invariants": 0.0, "hyperbolic_lengths": 0.0}
    for k, (x, y, u) in enumerate(zip(base["invariants"], this["invariants"], base["uncertainty"])):
        ratio = abs(x - y) / u if u else (0.0 if x == y else float("inf"))
        worst["invariants"] = max(worst["invariants"], ratio)
        if ratio > FACTOR:
            failures.append("invariant %d: %.12g -> %.12g (uncertainty %.3g)" % (k, x, y, u))
    by_min = {c["loop"]["min_vertex"]: c for c in this["circles"]}
    for c in base["circles"]:
        d = by_min[c["loop"]["min_vertex"]]
        x, y, u = c["hyperbolic_length"], d["hyperbolic_length"], c["hyperbolic_length_uncertainty"]
        ratio = abs(x - y) / u if u else (0.0 if x == y else float("inf"))
        worst["hyperbolic_lengths"] = max(worst["hyperbolic_lengths"], ratio)
        if ratio > FACTOR:
            failures.append("loop %d hyperbolic length: %.12g -> %.12g (uncertainty %.3g)" % (c["loop"]["min_vertex"], x, y, u))
    return worst, failures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--baseline", required=True, help="the CLI of the build to compare with (main's)")
    ap.add_argument("--mesh-dir", default=os.environ.get("CONFORMOD_MESH_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes")))
    ap.add_argument("--json")
    a = ap.parse_args()
    rows, failed = [], False
    for name in MESHES:
        path = os.path.join(a.mesh_dir, name)
        worst, failures = compare(module(a.baseline, path), module(os.path.join(a.build, "conformod"), path))
        rows.append({"mesh": name, "max_change_over_uncertainty": worst, "failures": failures})
        failed |= bool(failures)
        print("%s: invariants %.3g, hyperbolic lengths %.3g (largest |change| / baseline uncertainty; limit %g)%s" % (
            name, worst["invariants"], worst["hyperbolic_lengths"], FACTOR,
            "".join("\n  FAIL " + f for f in failures)))
    if a.json:
        json.dump({"baseline": a.baseline, "factor": FACTOR, "meshes": rows}, open(a.json, "w"), indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
