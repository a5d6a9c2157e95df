#!/usr/bin/env python3
"""Cost of the labelling-free (matched) circle-domain distance against main's build, in the same run.

  1. compare of two stored 11-loop descriptors: the beetle (CONFORMOD_MESH_DIR/multi11_beetle_bff.obj) and the
     beetle inverted in a sphere that misses it (conformally equivalent). Both descriptors are computed once with
     this build; then `conformod.compare(a, b)` (each build's default metric: main's `log`, this build's
     `matched`) is timed in a subprocess per build (median of repeated calls). Target: this build ≤ main + 10 ms.
  2. `conformod index query DB lion.obj` over 10,000 valid six-loop entries (bench_shape_index's
     synthetic_cd6_10k.db) plus the lion (multi6_chinese_lion_choi.obj, indexed once, so the query's descriptor
     comes from the index): whole process wall time, median of runs alternating main's and this build's CLI.
     Target: ≤ 0.5 s.

    PYTHONPATH=build/python python3 bench/verdict_benchmark.py --build build --main ../main/build \\
        --mesh-dir data/meshes [--json OUT.json]
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

TIMING = r"""
import json, sys, time
import conformod as cm
a, b = (cm.Descriptor.from_dict(json.load(open(p))) for p in sys.argv[1:3])
c = cm.compare(a, b)
times = []
for _ in range(int(sys.argv[3])):
    t = time.perf_counter(); cm.compare(a, b); times.append(time.perf_counter() - t)
times.sort()
print(json.dumps({"median_ms": 1e3 * times[len(times) // 2], "min_ms": 1e3 * times[0],
                  "verdict": str(c.equivalent), "distance": c.distance,
                  "metric": getattr(c, "metric", "log"), "reason": c.reason}))
"""


def inverted_obj(src, dst):
    """The OBJ with every vertex inverted in a sphere centred beside its bounding box (a conformal map)."""
    import numpy as np
    import conformod as cm
    V, F, _ = cm.read_mesh(src)
    lo, hi = V.min(axis=0), V.max(axis=0)
    size = np.linalg.norm(hi - lo)
    c = hi + np.array([0.4, 0.2, 0.6]) * size
    d = V - c
    W = c + size * size * d / np.sum(d * d, axis=1)[:, None]
    cm.write_obj(dst, W, F)


def python_env(build):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(build, "python")
    return env


def compare_timing(build, a_json, b_json, repeats):
    out = subprocess.run([sys.executable, "-c", TIMING, a_json, b_json, str(repeats)], env=python_env(build),
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build")
    p.add_argument("--main", required=True, help="baseline build folder (main's)")
    p.add_argument("--mesh-dir", default=os.environ.get("CONFORMOD_MESH_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes")))
    p.add_argument("--work", default=None, help="scratch folder (default: a temporary one)")
    p.add_argument("--repeats", type=int, default=50)
    p.add_argument("--runs", type=int, default=7)
    p.add_argument("--json")
    args = p.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="verdict_bench_")
    os.makedirs(work, exist_ok=True)
    sys.path.insert(0, os.path.join(args.build, "python"))
    import conformod as cm
    results = {"work": work}

    # 1. compare of two stored 11-loop descriptors
    beetle = os.path.join(args.mesh_dir, "multi11_beetle_bff.obj")
    inverted = os.path.join(work, "beetle_inverted.obj")
    descriptors = []
    for name, path in (("beetle", beetle), ("beetle_inverted", inverted)):
        out = os.path.join(work, name + ".descriptor.json")
        if not os.path.exists(out):
            if path == inverted:
                inverted_obj(beetle, inverted)
            t = time.monotonic()
            d = cm.describe(path)
            print(f"{name}: descriptor in {time.monotonic() - t:.1f} s", file=sys.stderr)
            with open(out, "w") as f:
                json.dump(d.to_dict(), f)
        descriptors.append(out)
    results["compare_11_loops"] = {
        "main": compare_timing(args.main, *descriptors, args.repeats),
        "this": compare_timing(args.build, *descriptors, args.repeats)}
    r = results["compare_11_loops"]
    r["extra_ms"] = r["this"]["median_ms"] - r["main"]["median_ms"]

    # 2. index query over 10,000 six-loop entries, whole process
    bench_dir = os.path.join(work, "shape")
    subprocess.run([os.path.join(args.build, "bench", "bench_shape_index"), f"--work-dir={bench_dir}",
                    "--benchmark_filter=circle_domain6", "--benchmark_format=json",
                    f"--benchmark_out={os.path.join(work, 'bench_shape_index.json')}"],
                   check=True, capture_output=True)
    with open(os.path.join(work, "bench_shape_index.json")) as f:
        results["library_query_ms"] = {b["name"]: b["real_time"] for b in json.load(f)["benchmarks"]}
    db = os.path.join(work, "cd6_with_lion.db")
    lion = os.path.join(args.mesh_dir, "multi6_chinese_lion_choi.obj")
    if not os.path.exists(db):
        shutil.copy(os.path.join(bench_dir, "synthetic_cd6_10k.db"), db)
        subprocess.run([os.path.join(args.build, "conformod"), "index", "add", db, lion], check=True,
                       capture_output=True)
    walls = {"main": [], "this": []}
    cpus = {"main": [], "this": []}
    answers = {}
    for _ in range(args.runs):
        for who, build in (("main", args.main), ("this", args.build)):
            t, r = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
            out = subprocess.run([os.path.join(build, "conformod"), "index", "query", db, lion, "--json"],
                                 check=True, capture_output=True, text=True).stdout
            walls[who].append(time.monotonic() - t)
            r2 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus[who].append(r2.ru_utime - r.ru_utime + r2.ru_stime - r.ru_stime)
            answers[who] = json.loads(out)
    results["load_average"] = os.getloadavg()
    results["index_query_10k_six_loops"] = {
        who: {"median_s": statistics.median(w), "min_s": min(w), "runs": len(w),
              "median_cpu_s": statistics.median(cpus[who]), "search_s": answers[who].get("search_s"),
              "metric": answers[who].get("metric"),
              "nearest": [(n["distance"], n["path"]) for n in answers[who]["neighbours"]]}
        for who, w in walls.items()}

    c, q = results["compare_11_loops"], results["index_query_10k_six_loops"]
    print("| measurement | main | this build | target |\n|---|---:|---:|---|")
    print(f"| compare of two stored 11-loop descriptors (beetle, inverted beetle), ms | {c['main']['median_ms']:.3f} "
          f"({c['main']['metric']}) | {c['this']['median_ms']:.3f} ({c['this']['metric']}) | ≤ main + 10 ms |")
    print(f"| index query, 10,000 six-loop entries, whole process, wall s | {q['main']['median_s']:.3f} "
          f"({q['main']['metric']}) | {q['this']['median_s']:.3f} ({q['this']['metric']}) | ≤ 0.5 s |")
    print(f"| ... CPU s (user + system) | {q['main']['median_cpu_s']:.3f} | {q['this']['median_cpu_s']:.3f} | |")
    print(f"load average {results['load_average']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
