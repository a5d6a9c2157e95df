#!/usr/bin/env python3
"""Issue #26's hub-vertex target: a disk made of one fan of N triangles around a centre vertex (degree N), the
worst degree distribution for the multigrid set-up. For this build and a baseline build in the same run:
  * fan of 20,000 triangles, `--order 1 --solver iterative` (the baseline ran past 60 s);
  * fan of 1M triangles, `--order 1 --solver iterative` and the default solver (the baseline grew to 23.6 GB):
    target <= 5 s wall and <= 1 GB peak RSS;
  * fan of 1M triangles with `--solver direct`, and of 250K with the default solver (the path's memory per dof);
  * real scans with `--solver iterative` and with the default solver, and (--subdivided DIR, e.g. bench_module's
    mesh folder) the midpoint-subdivided scans with the default solver: the brackets must be the baseline's (bit for
    bit where both take the same path, to rounding where auto now takes another).
Every run gets --timeout seconds and an address-space limit of --memory-gb (so the baseline's quadratic set-up
cannot take the machine); a run stopped by either is reported as such.

Usage: bench/hub_vertex.py BUILD_DIR --baseline path/to/conformod [--repeats N] [--subdivided DIR] [--json OUT]
Peak RSS: the child's ru_maxrss (os.wait4); CPU = user + system. One run at a time, this build and the baseline
alternating; with --repeats the run of least wall time of each is kept. The fan's corners are the
rim's quarter points, where its module is exactly 1 (the polygon's rotation by 90 degrees swaps its sides).
"""
import argparse
import json
import math
import os
import resource
import subprocess
import tempfile
import time

MESHES = os.environ.get("CONFORMOD_MESH_DIR",
                        os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes"))
SCANS = ["disk_face_bff.obj", "annulus_amoeba_planar_choi.obj"]


def write_fan(n, path):
    """Centre vertex (OBJ id 1) and n rim vertices on the unit circle; triangles (centre, k, k + 1)."""
    with open(path, "w") as f:
        f.write("v 0 0 0\n")
        for k in range(n):
            t = 2 * math.pi * k / n
            f.write(f"v {math.cos(t):.17g} {math.sin(t):.17g} 0\n")
        for k in range(n):
            f.write(f"f 1 {k + 2} {(k + 1) % n + 2}\n")
    return ",".join(str(1 + k * n // 4) for k in range(4))  # 0-based file ids of the rim's quarter points


def run(cli, args, timeout=None, memory_gb=None):
    def limit():
        if memory_gb:
            b = int(memory_gb * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (b, b))
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.monotonic()
        p = subprocess.Popen([cli] + args, stdout=out, stderr=err, preexec_fn=limit)
        timed_out = False
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if timeout and time.monotonic() - t0 > timeout:
                p.kill()
                timed_out = True
            time.sleep(0.05)
        wall = time.monotonic() - t0
        code = os.waitstatus_to_exitcode(status)
        r = {"wall_s": round(wall, 3), "cpu_s": round(usage.ru_utime + usage.ru_stime, 3),
             "peak_rss_mb": round(usage.ru_maxrss / 1024.0, 1), "exit": code}
        if timed_out:
            r["stopped"] = f"timeout {timeout} s"
            return r
        out.seek(0)
        err.seek(0)
        if code != 0:
            r["error"] = err.read().decode().strip()[-200:]
            return r
        j = json.loads(out.read())
        r.update({"module": j["module"], "bounds": j["bounds"], "solver": j["solver"]["method"],
                  "cg_iterations": j["solver"].get("cg_iterations"), "levels": j["solver"].get("multigrid_levels"),
                  "estimate_mb": j["solver"].get("direct_memory_estimate_mb"),
                  "factorizations": j["solver"].get("factorizations")})
        return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--memory-gb", type=float, default=3)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--subdivided", help="folder of bench_module's subdivided scans (*.obj), run with the default solver")
    ap.add_argument("--json")
    a = ap.parse_args()
    cli = os.path.join(a.build, "conformod")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        cases = []
        for n, extra in ((20000, ["--order", "1", "--solver", "iterative"]),
                         (1000000, ["--order", "1", "--solver", "iterative"]), (1000000, []),
                         (1000000, ["--solver", "direct"]), (250000, [])):
            path = os.path.join(tmp, f"fan{n}.obj")
            corners = write_fan(n, path) if not os.path.exists(path) else ",".join(str(1 + k * n // 4) for k in range(4))
            cases.append((f"fan of {n} triangles {' '.join(extra) or '(default solver)'}", [path, "--corners", corners] + extra))
        for scan in SCANS:
            path = os.path.join(MESHES, scan)
            corners = ["--corners", "auto"] if scan.startswith("disk") else []
            cases.append((f"{scan} --solver iterative", [path] + corners + ["--solver", "iterative"]))
            cases.append((f"{scan} (default solver)", [path] + corners))
        if a.subdivided:
            for name in sorted(os.listdir(a.subdivided)):
                if name.endswith(".obj"):
                    corners = ["--corners", "auto"] if name.startswith("disk") else []
                    cases.append((f"{name} (default solver)", [os.path.join(a.subdivided, name)] + corners))
        for name, args in cases:
            best = {}
            for _ in range(a.repeats):
                for build, path in (("this", cli), ("baseline", a.baseline)):
                    r = run(path, ["module"] + args + ["--json"], timeout=a.timeout, memory_gb=a.memory_gb)
                    if build not in best or r["wall_s"] < best[build]["wall_s"]:
                        best[build] = r
            for build in ("this", "baseline"):
                r = best[build]
                r.update({"case": name, "build": build})
                rows.append(r)
                print(json.dumps(r), flush=True)
    for name in dict.fromkeys(r["case"] for r in rows):
        this, base = [r for r in rows if r["case"] == name]
        if "bounds" in this and "bounds" in base:
            print(json.dumps({"case": name, "identical_bounds": this["bounds"] == base["bounds"]}))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
