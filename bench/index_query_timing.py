#!/usr/bin/env python3
"""Whole-process cost of `conformod index query` on 10,000 six-loop entries (issue #21 target: <= 0.5 s), this build
against a baseline build (main's) in the same run, plus the library-level costs that explain it.

The index (bench_shape_index's synthetic_cd6_10k.db, 10,000 valid random six-loop circle domains) is built once in
WORK/shape, copied, and the lion (multi6_chinese_lion_choi.obj, a real six-loop scan) is added once with this build, so
the query's descriptor comes from the index and the process does what a user's repeated query does: start, open the
index, hash the file, read every six-loop row, the matched distance per row, JSON. Runs alternate between the builds;
for each process: wall time, CPU seconds (getrusage of the child: user + system) and the 1-minute load average
before it. Breakdown processes: `conformod --version` (start-up and dynamic linking) and `--metric log` (the same scan
without the matched distance). Best and median are reported; on a loaded machine compare CPU seconds. With
--max-load L each round of runs first waits (up to --wait seconds in all) until the 1-minute load average is <= L, so
that a quiet moment of a shared machine gives the wall times. With --realtime every timed process runs under
`chrt -f 1` (SCHED_FIFO; needs root): it gets a core as soon as it is runnable, so its wall time approaches an idle
machine's even when other processes load it (it still shares caches, memory bandwidth and the disk).

    bench/index_query_timing.py --build build --main /work/main/build [--mesh-dir data/meshes] [--runs 9]
        [--max-load L --wait SECONDS] [--realtime] [--work DIR] [--json OUT.json]
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import time


def timed(cmd):
    load = os.getloadavg()[0]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.monotonic() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "load": load}, out


def summary(samples):
    w = [s["wall_s"] for s in samples]
    c = [s["cpu_s"] for s in samples]
    best = min(samples, key=lambda s: s["wall_s"])
    return {"runs": len(samples), "best_wall_s": best["wall_s"], "load_at_best": best["load"],
            "median_wall_s": statistics.median(w), "best_cpu_s": min(c), "median_cpu_s": statistics.median(c),
            "load_min": min(s["load"] for s in samples), "load_max": max(s["load"] for s in samples)}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build")
    p.add_argument("--main", required=True, help="baseline build folder (main's)")
    p.add_argument("--mesh-dir", default=os.environ.get("CONFORMOD_MESH_DIR", os.path.join(here, "..", "data", "meshes")))
    p.add_argument("--work", default=os.path.join("/tmp", "conformod_index_query_timing"))
    p.add_argument("--runs", type=int, default=9)
    p.add_argument("--max-load", type=float, help="wait before each round until the 1-minute load is at most this")
    p.add_argument("--wait", type=float, default=600, help="longest total wait for --max-load, seconds")
    p.add_argument("--realtime", action="store_true", help="run every timed process under chrt -f 1")
    p.add_argument("--json")
    a = p.parse_args()
    prefix = ["chrt", "-f", "1"] if a.realtime else []
    deadline = time.monotonic() + a.wait
    os.makedirs(a.work, exist_ok=True)
    shape_dir = os.path.join(a.work, "shape")
    lib_json = os.path.join(a.work, "bench_shape_index.json")
    subprocess.run([os.path.join(a.build, "bench", "bench_shape_index"), f"--work-dir={shape_dir}",
                    "--benchmark_filter=circle_domain6|beetle", "--benchmark_format=json",
                    f"--benchmark_out={lib_json}"], check=True, capture_output=True)
    with open(lib_json) as f:
        library = {b["name"]: {"real_ms": b["real_time"], "cpu_ms": b["cpu_time"], "label": b.get("label", "")}
                   for b in json.load(f)["benchmarks"]}
    db = os.path.join(a.work, "cd6_10k_with_lion.db")
    lion = os.path.join(a.mesh_dir, "multi6_chinese_lion_choi.obj")
    if not os.path.exists(db):
        shutil.copy(os.path.join(shape_dir, "synthetic_cd6_10k.db"), db)
        subprocess.run([os.path.join(a.build, "conformod"), "index", "add", db, lion], check=True, capture_output=True)
    builds = {"main": a.main, "this": a.build}
    cases = {"query": ["index", "query", db, lion, "--json"],
             "query_log": ["index", "query", db, lion, "--json", "--metric", "log"],
             "version": ["--version"]}
    samples = {who: {case: [] for case in cases} for who in builds}
    answers = {}
    for _ in range(a.runs):
        while a.max_load is not None and os.getloadavg()[0] > a.max_load and time.monotonic() < deadline:
            time.sleep(5)
        for who, build in builds.items():
            for case, args in cases.items():
                s, out = timed(prefix + [os.path.join(build, "conformod")] + args)
                samples[who][case].append(s)
                if case == "query":
                    answers[who] = json.loads(out)
    result = {"library": library, "processes": {who: {case: summary(v) for case, v in c.items()}
                                                 for who, c in samples.items()},
              "nearest": {who: [(n["distance"], n["path"]) for n in ans["neighbours"]] for who, ans in answers.items()},
              "metric": {who: ans.get("metric") for who, ans in answers.items()},
              "realtime": a.realtime,
              "samples": samples}
    pr = result["processes"]
    print("| process | build | best wall s (load) | median wall s | best CPU s | median CPU s | load range |")
    print("|---|---|---|---|---|---|---|")
    for case in cases:
        for who in builds:
            s = pr[who][case]
            print(f"| {case} | {who} | {s['best_wall_s']:.3f} ({s['load_at_best']:.1f}) | {s['median_wall_s']:.3f} | "
                  f"{s['best_cpu_s']:.3f} | {s['median_cpu_s']:.3f} | {s['load_min']:.1f}-{s['load_max']:.1f} |")
    print("\n| library benchmark | real ms | CPU ms |\n|---|---|---|")
    for name, b in library.items():
        print(f"| {name} ({b['label']}) | {b['real_ms']:.3f} | {b['cpu_ms']:.3f} |")
    same = result["nearest"]["main"] == result["nearest"]["this"]
    print(f"\nsame neighbours and distances in both builds: {same}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
