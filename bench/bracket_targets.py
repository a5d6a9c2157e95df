#!/usr/bin/env python3
"""Issue #10 targets: bracket width against time, memory and vertex count, through the CLI as a user runs it.

Usage: bench/bracket_targets.py BUILD_DIR [OUT_JSON]
Every run is a separate `conformod module ... --json` process; wall time and peak resident memory (getrusage
ru_maxrss of that child, via os.wait4) are of the whole process, file read included. Writes one JSON document
(machine-readable) and prints a Markdown summary (the tables of bench/RESULTS.md).
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
OUT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(BUILD, "bench", "bracket_targets.json")
CLI = os.path.join(BUILD, "conformod")
MESHES = os.environ.get("CONFORMOD_MESH_DIR",
                        os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes"))
FACE = os.path.join(MESHES, "disk_face_bff.obj")
FACE_CORNERS = "610,106,2303,14923"
SC = [((7, 5), (-1, 2), 1.17336589158553), ((8, 3), (-1, 1), 0.71853428024898)]  # docs/math.md "Quadrilateral"


def run_measured(args):
    """(JSON output, wall seconds, peak RSS in MB of this very child: os.wait4's rusage) of one CLI process."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen([CLI] + args, stdout=out, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if p.returncode != 0:
            raise RuntimeError(f"{args}: exit {p.returncode}: {err.read().decode()}")
        return json.loads(out.read()), wall, usage.ru_maxrss / 1024.0, usage.ru_utime + usage.ru_stime


def best_of(args, repeats=3):
    runs = [run_measured(args) for _ in range(repeats)]
    walls = sorted(r[1] for r in runs)
    cpus = sorted(r[3] for r in runs)
    return runs[0][0], walls[len(walls) // 2], walls[0], max(r[2] for r in runs), cpus[len(cpus) // 2]


def relative_width(j):
    lo, hi = j["bounds"]
    return (hi - lo) / j["module"]


def fitted_order(points):
    """Least-squares slope of log(width) against log(vertices), negated (width ~ N^-order)."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(w) for _, w in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return -sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def punched_annulus(src, dst):
    """The face scan with the one-ring of its most central vertex removed: a thin annulus (r < 0.01)."""
    V, F = [], []
    for line in open(src):
        if line.startswith("v "):
            V.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            F.append([int(t.split("/")[0]) - 1 for t in line.split()[1:]])
    c = [sum(v[k] for v in V) / len(V) for k in range(3)]
    centre = min(range(len(V)), key=lambda i: sum((V[i][k] - c[k]) ** 2 for k in range(3)))
    with open(dst, "w") as out:
        for v in V:
            out.write("v %.17g %.17g %.17g\n" % tuple(v))
        for f in F:
            if centre not in f:
                out.write("f " + " ".join(str(i + 1) for i in f) + "\n")
    return dst


def main():
    os.makedirs(os.path.dirname(OUT) or ".", exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="conformod_bench_")
    results = {"targets": [], "width_vs_vertices": []}

    # Target 1: face scan, relative width <= 1e-4 in <= 1 s and <= 1e-5 in <= 3 s (whole process).
    for tol, limit in ((1e-4, 1.0), (1e-5, 3.0)):
        j, median, fastest, rss, cpu = best_of(["module", FACE, "--corners", FACE_CORNERS, "--refine-to", str(tol), "--json"])
        results["targets"].append({"case": "disk_face_bff", "tolerance": tol, "time_limit_s": limit,
                                   "relative_width": relative_width(j), "median_s": median, "fastest_s": fastest, "cpu_s": cpu,
                                   "peak_rss_mb": rss, "vertices": j["refinement"]["vertices"],
                                   "rounds": j["refinement"]["rounds"]})

    # Target 2: the Schwarz–Christoffel quadrilaterals, --refine-to 1e-6, bracket contains the published value.
    for k, (A, B, h) in enumerate(SC):
        path = os.path.join(tmp, f"sc{k}.obj")
        g = subprocess.run([CLI, "generate", "polygon", path, "--A", str(A[0]), str(A[1]), "--B", str(B[0]), str(B[1]),
                            "--max-edge", "0.4"], capture_output=True, check=True)
        corners = ",".join(str(c) for c in json.loads(g.stdout)["corners"])
        j, median, fastest, rss, cpu = best_of(["module", path, "--corners", corners, "--refine-to", "1e-6", "--json"])
        lo, hi = j["bounds"]
        results["targets"].append({"case": f"SC A={A} B={B}", "tolerance": 1e-6, "time_limit_s": 3.0,
                                   "relative_width": relative_width(j), "contains_published": lo <= h <= hi,
                                   "median_s": median, "fastest_s": fastest, "cpu_s": cpu, "peak_rss_mb": rss,
                                   "vertices": j["refinement"]["vertices"], "rounds": j["refinement"]["rounds"]})
        results.setdefault("sc_paths", []).append((path, corners))

    # Target 2b (issue #23): the same quadrilaterals to 1e-10 (<= 5 s, <= 1 GB, containing the 14-digit value), and
    # 1e-13, below the bracket's floating-point floor: answered after the first solve with the measured floor.
    for (path, corners), (A, B, h) in zip(results["sc_paths"], SC):
        for tol in (1e-10, 1e-13):
            j, median, fastest, rss, cpu = best_of(["module", path, "--corners", corners, "--refine-to", str(tol),
                                                    "--json"], repeats=1)
            lo, hi = j["bounds"]
            ref = j["refinement"]
            results["targets"].append({"case": f"SC A={A} B={B}", "tolerance": tol, "time_limit_s": 5.0,
                                       "relative_width": relative_width(j), "contains_published": lo <= h <= hi,
                                       "rounding_floor": ref.get("rounding_floor"),
                                       "below_rounding_floor": ref.get("below_rounding_floor", False),
                                       "solver": j["solver"]["method"], "median_s": median, "cpu_s": cpu,
                                       "peak_rss_mb": rss, "vertices": ref["vertices"], "rounds": ref["rounds"]})

    # Target 3: a thin annulus (the face scan with a punched hole), --refine-to 1e-4 within 10 s and 1 GB.
    ring = punched_annulus(FACE, os.path.join(tmp, "face_punched.obj"))
    j, median, fastest, rss, cpu = best_of(["module", ring, "--refine-to", "1e-4", "--json"], repeats=1)
    results["targets"].append({"case": "face scan, punched one-ring (annulus)", "tolerance": 1e-4, "time_limit_s": 10.0,
                               "module": j["module"], "relative_width": relative_width(j), "median_s": median,
                               "fastest_s": fastest, "cpu_s": cpu, "peak_rss_mb": rss, "vertices": j["refinement"]["vertices"],
                               "rounds": j["refinement"]["rounds"]})

    # Width against vertex count: P1 uniform (midpoint subdivision), P1 and P2 adaptive (the refinement history).
    sc_path, sc_corners = results["sc_paths"][0]
    for name, path, corners, tol in (("disk_face_bff", FACE, FACE_CORNERS, 1e-5), ("SC A=(7,5) B=(-1,2)", sc_path, sc_corners, 1e-7)):
        series = {}
        current, uniform = path, []
        for level in range(3 if name == "disk_face_bff" else 5):
            j, _, _, _ = run_measured(["module", current, "--corners", corners, "--order", "1", "--json"])
            uniform.append((j["refinement"]["vertices"], relative_width(j)))
            nxt = os.path.join(tmp, f"uniform_{level}_{os.path.basename(path)}")
            subprocess.run([CLI, "generate", "subdivide", nxt, "--input", current], capture_output=True, check=True)
            current = nxt
        series["P1 uniform"] = uniform
        for order in (1, 2):
            j, _, _, _ = run_measured(["module", path, "--corners", corners, "--order", str(order), "--refine-to",
                                    str(tol if order == 2 else 10 * tol), "--max-vertices", "400000", "--json"])
            series[f"P{order} adaptive"] = [(s["vertices"], s["relative_width"]) for s in j["refinement"]["history"]]
        for label, points in series.items():
            tail = points[len(points) // 2:] if len(points) > 3 else points
            results["width_vs_vertices"].append({"case": name, "series": label, "points": points,
                                                 "order_in_N": fitted_order(tail) if len(tail) > 1 else None})

    results.pop("sc_paths")
    with open(OUT, "w") as f:
        json.dump(results, f, indent=1)

    print(f"load average at the end: {os.getloadavg()[0]:.1f} (wall times on a shared machine; CPU = user + system)")
    print()
    print("| case | tolerance | relative width reached | wall median (fastest) s | CPU s | limit s | peak RSS MB | vertices | rounds |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for t in results["targets"]:
        extra = "" if "contains_published" not in t else (" (contains published)" if t["contains_published"] else " (MISSES published)")
        print(f"| {t['case']} | {t['tolerance']:.0e} | {t['relative_width']:.2e}{extra} | {t['median_s']:.2f} "
              f"({t['fastest_s']:.2f}) | {t['cpu_s']:.2f} | {t['time_limit_s']} | {t['peak_rss_mb']:.0f} | {t['vertices']} | {t['rounds']} |")
    print()
    print("| case | series | (vertices, relative width) | fitted order in N (second half) |")
    print("|---|---|---|---:|")
    for s in results["width_vs_vertices"]:
        pts = ", ".join(f"({n}, {w:.2e})" for n, w in s["points"])
        order = "" if s["order_in_N"] is None else f"{s['order_in_N']:.2f}"
        print(f"| {s['case']} | {s['series']} | {pts} | {order} |")


if __name__ == "__main__":
    main()
