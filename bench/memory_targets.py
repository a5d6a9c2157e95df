#!/usr/bin/env python3
"""Issue #10's memory target: peak RSS and CPU of `conformod module MESH --corners auto --json` (annuli without
--corners) at ~250K, ~500K and ~1M vertices, P1 and P2, for this build and a baseline build in the same run.

Usage: bench/memory_targets.py BUILD_DIR [--baseline path/to/conformod] [--json OUT] [--skip-baseline-above N]
The meshes are real scans midpoint-subdivided by `conformod generate subdivide` (same surface, 4x vertices per
step). Peak RSS is the child's own ru_maxrss (os.wait4); CPU = user + system of that process. Runs one at a time.
--skip-baseline-above: baseline runs of more than N dofs-equivalent vertices x order are skipped (a P2 Cholesky of a
million vertices needs several GB and many minutes on this machine); they are listed as not run.
"""
import argparse
import json
import os
import subprocess
import tempfile

MESHES = os.environ.get("CONFORMOD_MESH_DIR",
                        os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "meshes"))
CASES = [  # (name, source scan, subdivisions, needs corners)
    ("disk_face_bff, subdivided twice", "disk_face_bff.obj", 2, True),
    ("annulus_amoeba_planar, subdivided three times", "annulus_amoeba_planar_choi.obj", 3, False),
    ("disk_brain_cortex, subdivided twice", "disk_brain_cortex_choi.obj", 2, True),
    ("disk_face_bff, subdivided three times", "disk_face_bff.obj", 3, True),
]


def run(cli, args):
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen([cli] + args, stdout=out, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        code = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if code != 0:
            return {"exit": code, "error": err.read().decode().strip()}
        j = json.loads(out.read())
        lo, hi = j["bounds"]
        return {"exit": 0, "cpu_s": usage.ru_utime + usage.ru_stime, "peak_rss_mb": usage.ru_maxrss / 1024.0,
                "vertices": j["refinement"]["vertices"], "dofs": j["refinement"]["dofs"],
                "relative_width": (hi - lo) / j["module"], "module": j["module"],
                "method": j["solver"].get("method", "cholesky"), "cg_iterations": j["solver"].get("cg_iterations")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--baseline")
    ap.add_argument("--json")
    ap.add_argument("--skip-baseline-above", type=int, default=600000)
    ap.add_argument("--cases", type=int, nargs="*", help="indices into the case list (default: all)")
    a = ap.parse_args()
    cli = os.path.join(a.build, "conformod")
    tmp = tempfile.mkdtemp(prefix="conformod_memory_")
    rows = []
    for index, (name, source, levels, corners) in enumerate(CASES):
        if a.cases is not None and index not in a.cases:
            continue
        path = os.path.join(MESHES, source)
        for level in range(levels):
            nxt = os.path.join(tmp, f"{source}.{level + 1}.obj")
            if not os.path.exists(nxt):
                subprocess.run([cli, "generate", "subdivide", nxt, "--input", path], capture_output=True, check=True)
            path = nxt
        for order in (1, 2):
            args = ["module", path, "--json", "--order", str(order)] + (["--corners", "auto"] if corners else [])
            row = {"case": name, "order": order, "now": run(cli, args)}
            vertices = row["now"].get("vertices", 0)
            if a.baseline:
                row["baseline"] = (run(a.baseline, args) if vertices * (4 if order == 2 else 1) <= a.skip_baseline_above * 4
                                   else {"exit": None, "error": "not run (predicted several GB)"})
            rows.append(row)
            print(json.dumps(row), flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    print()
    print("| mesh | vertices | order | baseline: CPU s, peak RSS MB, width | now: CPU s, peak RSS MB, width | now: solver (CG iterations) |")
    print("|---|---:|---:|---:|---:|---|")

    def cell(r):
        if r is None:
            return ""
        if r.get("exit") != 0:
            return r.get("error", "failed")
        return f"{r['cpu_s']:.1f}, {r['peak_rss_mb']:.0f}, {r['relative_width']:.2e}"

    for r in rows:
        now = r["now"]
        solver = now.get("method", "") + (f" ({now['cg_iterations']})" if now.get("cg_iterations") else "")
        print(f"| {r['case']} | {now.get('vertices', '')} | P{r['order']} | {cell(r.get('baseline'))} | {cell(now)} | {solver} |")


if __name__ == "__main__":
    main()
