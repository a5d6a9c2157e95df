#!/usr/bin/env python3
"""Issue #23 "brackets to 1e-10": every Schwarz–Christoffel quadrilateral of the test set (docs/math.md
"Quadrilateral") with `module --refine-to 1e-10`, target <= 5 s and <= 1 GB whole process, the bracket holding the
14-digit value; each build given is run in the same minutes, alternating, so the figures compare.

Usage: bench/refine_to_targets.py OUT_JSON BUILD [BUILD ...]   (e.g. build /work/main/build)
Whole process per run (bracket_targets.run_measured: wall, peak RSS and user + system CPU of the child, from
os.wait4). Writes one JSON document and prints a Markdown table.
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bracket_targets  # noqa: E402  (run_measured, SC: the polygons and their values)

TOLERANCE = 1e-10


def main():
    out, builds = sys.argv[1], sys.argv[2:]
    tmp = tempfile.mkdtemp(prefix="conformod_refine_to_")
    cases = []
    for k, (A, B, h) in enumerate(bracket_targets.SC):
        path = os.path.join(tmp, f"sc{k}.obj")
        g = subprocess.run([os.path.join(builds[0], "conformod"), "generate", "polygon", path, "--A", str(A[0]),
                            str(A[1]), "--B", str(B[0]), str(B[1]), "--max-edge", "0.4"],
                           capture_output=True, check=True)
        cases.append((f"A={A[0]}+{A[1]}i B={B[0]}+{B[1]}i", path,
                      ",".join(str(c) for c in json.loads(g.stdout)["corners"]), h))
    rows = []
    for name, path, corners, h in cases:
        for build in builds:
            bracket_targets.CLI = os.path.join(build, "conformod")
            j, wall, rss, cpu = bracket_targets.run_measured(
                ["module", path, "--corners", corners, "--refine-to", str(TOLERANCE), "--json"])
            lo, hi = j["bounds"]
            ref = j["refinement"]
            rows.append({"case": name, "build": build, "tolerance": TOLERANCE, "wall_s": wall, "cpu_s": cpu,
                         "peak_rss_mb": rss, "relative_width": ref["relative_width"], "bounds": [lo, hi],
                         "contains_published": lo <= h <= hi, "rounding_floor": ref["rounding_floor"],
                         "dofs": ref["dofs"], "rounds": ref["rounds"], "solver": j["solver"]["method"],
                         "cg_iterations": j["solver"].get("cg_iterations", 0),
                         "dofs_per_round": [s["dofs"] for s in ref["history"]]})
    with open(out, "w") as f:
        json.dump({"load_average_end": os.getloadavg()[0], "runs": rows}, f, indent=1)
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (CPU = user + system of the process)")
    print()
    print("| case | build | CPU s | wall s | peak RSS MB | relative width | holds value | floor | dofs | rounds | CG its |")
    print("|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['case']} | {r['build']} | {r['cpu_s']:.2f} | {r['wall_s']:.2f} | {r['peak_rss_mb']:.0f} | "
              f"{r['relative_width']:.2e} | {'yes' if r['contains_published'] else 'NO'} | {r['rounding_floor']:.1e} | "
              f"{r['dofs']} | {r['rounds']} | {r['cg_iterations']} |")


if __name__ == "__main__":
    main()
