#!/usr/bin/env python3
"""Circle-domain speed (issues #9, #23): whole-process `conformod module MESH --json` on the real scans with n >= 3
boundary loops, with and without the error estimate (`--no-error-estimate`), for this build and a baseline build
measured in the same run (interleaved, so drifting load hits both), plus bench_circle_domain (the hyperbolic solve
against the Euclidean flow on the same mesh, process CPU time).

CPU seconds are user + system of the child (os.wait4); on a shared machine they are the steadier figure.
Each run's invariants are checked against the baseline's within the reported uncertainty.

Usage: bench/circle_domain_process.py BUILD [--baseline CLI] [--repeats N] [--json OUT.json] [--no-solves]
Writes markdown to stdout.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

MESHES = [
    ("face_mask_4loops", "multi4_face_mask_eyes_mouth_choi.obj"),
    ("face_alex_4loops", "multi4_face_alex_eyes_mouth_choi.obj"),
    ("lion_6loops", "multi6_chinese_lion_choi.obj"),
    ("beetle_11loops", "multi11_beetle_bff.obj"),
    ("bunny_5loops", "multi5_stanford_bunny_scan_gpp.off"),
]


def run(cmd):
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit("failed: " + " ".join(cmd))
    return json.loads(out), ru.ru_utime + ru.ru_stime, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--baseline", required=True, help="the CLI of the build to compare with (main's)")
    ap.add_argument("--mesh-dir", default=os.environ.get("CONFORMOD_MESH_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes")))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--no-solves", action="store_true", help="skip bench_circle_domain")
    a = ap.parse_args()
    cli = os.path.join(a.build, "conformod")
    builds = [("baseline", a.baseline), ("this", cli)]
    rows = []
    for name, file in MESHES:
        path = os.path.join(a.mesh_dir, file)
        for estimate in (True, False):
            flags = [] if estimate else ["--no-error-estimate"]
            cpu = {b: [] for b, _ in builds}
            wall = {b: [] for b, _ in builds}
            result = {}
            for _ in range(a.repeats):
                for b, exe in builds:
                    j, c, w = run([exe, "module", path, "--json"] + flags)
                    cpu[b].append(c)
                    wall[b].append(w)
                    result[b] = j
            base, this = result["baseline"], result["this"]
            # Same result within the uncertainty (bitwise equal when nothing changed).
            unc = this["uncertainty"] if estimate else [0.0] * len(this["invariants"])
            deviation = max(abs(x - y) - (u if u is not None else 0)
                            for x, y, u in zip(base["invariants"], this["invariants"], unc))
            rows.append({
                "mesh": name, "vertices": this["input"]["vertices"], "estimate": estimate,
                "cpu_s": {b: {"min": min(v), "median": statistics.median(v)} for b, v in cpu.items()},
                "wall_s": {b: {"min": min(v), "median": statistics.median(v)} for b, v in wall.items()},
                "max_invariant_change_beyond_uncertainty": max(deviation, 0.0),
                "max_invariant_change": max(abs(x - y) for x, y in zip(base["invariants"], this["invariants"])),
            })
            print("%s %s: %.2f -> %.2f CPU s" % (name, "estimate" if estimate else "no estimate",
                                                 min(cpu["baseline"]), min(cpu["this"])), file=sys.stderr)
    solves = []
    if not a.no_solves:
        out = os.path.join(a.build, "bench", "bench_circle_domain.json")
        subprocess.run([os.path.join(a.build, "bench", "bench_circle_domain"), "--benchmark_repetitions=%d" % a.repeats,
                        "--benchmark_filter=^(hyperbolic_solve|euclidean_flow)/[a-z_0-9]+/",
                        "--benchmark_out=" + out, "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL)
        for bm in json.load(open(out))["benchmarks"]:
            # With repetitions: the "min" aggregate; a single repetition has only its iteration row.
            if bm.get("aggregate_name") == "min" or (a.repeats == 1 and bm.get("run_type") == "iteration"):
                solves.append({"name": bm["run_name"].split("/iterations")[0], "cpu_ms": bm["cpu_time"],
                               "newton_steps": bm.get("newton_steps"), "vertices": bm.get("vertices")})
    load = open("/proc/loadavg").read().split()[0]
    if a.json:
        json.dump({"load_average": float(load), "baseline": a.baseline, "module": rows, "solves": solves},
                  open(a.json, "w"), indent=1)
    print("load average at the end: %s; CPU s = user + system of the process, wall = start to exit; min (median)"
          " of %d runs\n"
          % (load, a.repeats))
    print("| mesh | vertices | estimate | baseline CPU s | this CPU s | baseline wall s | this wall s | wall speed-up |"
          " max invariant change |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        b, t = r["cpu_s"]["baseline"], r["cpu_s"]["this"]
        bw, tw = r["wall_s"]["baseline"], r["wall_s"]["this"]
        print("| %s | %d | %s | %.2f (%.2f) | %.2f (%.2f) | %.2f (%.2f) | %.2f (%.2f) | %.1fx | %.1e |" % (
            r["mesh"], r["vertices"], "yes" if r["estimate"] else "no", b["min"], b["median"], t["min"], t["median"],
            bw["min"], bw["median"], tw["min"], tw["median"], bw["min"] / tw["min"], r["max_invariant_change"]))
    if solves:
        print("\n| mesh | mesh size | hyperbolic solve CPU ms (Newton steps) | Euclidean flow CPU ms (Newton steps) | ratio |")
        print("|---|---|---:|---:|---:|")
        by = {s["name"]: s for s in solves}
        for s in solves:
            if not s["name"].startswith("hyperbolic_solve/"):
                continue
            key = s["name"][len("hyperbolic_solve/"):]
            e = by.get("euclidean_flow/" + key)
            if e:
                print("| %s | %d vertices | %.0f (%d) | %.0f (%d) | %.2f |" % (
                    key, s["vertices"], s["cpu_ms"], s["newton_steps"], e["cpu_ms"], e["newton_steps"],
                    s["cpu_ms"] / e["cpu_ms"]))


if __name__ == "__main__":
    main()
