#!/usr/bin/env python3
"""Issue #22 targets: whole-process time of `conformod module --json` on period matrices.

Usage: bench/period_matrix_targets.py BUILD_DIR [REFERENCE_BUILD_DIR] [OUT_JSON]
Meshes are generated with the build's own `conformod generate` (pretzels of genus 3 and 2; the Schottky double of a
planar domain with 4 holes, genus 4). Each case runs 3 separate processes; wall time and CPU time (user + system of
that child, os.wait4) of the fastest run are reported, with the load average, since a shared machine's wall time is
mostly waiting. When REFERENCE_BUILD_DIR is given (main's build), every case also runs with its binary in the same
session, and its torus of about the same size as a yardstick. Each case also runs with `--order 2` (P2 elements,
opt-in for period matrices) to show what P2 costs. Writes one JSON document and prints the Markdown table of bench/RESULTS.md.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
REFERENCE = sys.argv[2] if len(sys.argv) > 2 and sys.argv[2] != "-" else None
OUT = sys.argv[3] if len(sys.argv) > 3 else os.path.join(BUILD, "bench", "period_matrix_targets.json")
CLI = os.path.join(BUILD, "conformod")


def run(cli, args):
    """(stdout JSON, wall s, cpu s) of one child process."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen([cli] + args, stdout=out, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        if os.waitstatus_to_exitcode(status) != 0:
            raise RuntimeError(f"{args}: {err.read().decode()}")
        return json.loads(out.read()), wall, usage.ru_utime + usage.ru_stime


def best(cli, args, repeats=3):
    runs = [run(cli, args) for _ in range(repeats)]
    doc = runs[0][0]
    return doc, min(r[1] for r in runs), min(r[2] for r in runs)


def main():
    tmp = tempfile.mkdtemp(prefix="period_matrix_bench_")
    holes = "-0.5,0,0.12,-0.15,0.1,0.1,0.2,-0.1,0.1,0.5,0.05,0.12"
    cases = [
        ("genus 3 pretzel", ["pretzel", "--genus", "3", "--max-edge", "0.075"], [], 0.15),
        ("genus 2 pretzel", ["pretzel", "--genus", "2", "--max-edge", "0.0175"], [], 1.0),
        ("genus 4 double (5-loop plane domain)", ["circle-domain", "--holes", holes, "--max-edge", "0.0122"],
         ["--method", "double"], 3.0),
    ]
    rows = []
    for name, gen, extra, target in cases:
        path = os.path.join(tmp, name.split()[0] + name.split()[1] + ".obj")
        subprocess.run([CLI, "generate", gen[0], path] + gen[1:], check=True, capture_output=True)
        doc, wall, cpu = best(CLI, ["module", path, "--json"] + extra)
        p2_doc, p2_wall, p2_cpu = best(CLI, ["module", path, "--json", "--order", "2"] + extra)
        row = {"case": name, "genus": doc["period_matrix"]["genus"], "vertices": doc["period_matrix"]["vertices"],
               "wall_s": wall, "cpu_s": cpu, "solve_s": doc["timings_s"]["solve"],
               "factor_s": doc["solver"]["factor_s"], "target_s": target, "p2_wall_s": p2_wall, "p2_cpu_s": p2_cpu,
               "width": max((e["bounds"][1] - e["bounds"][0]) / e["energy"] for e in doc["energy_spectrum"]),
               "p2_width": max((e["bounds"][1] - e["bounds"][0]) / e["energy"] for e in p2_doc["energy_spectrum"])}
        if REFERENCE:
            _, row["main_wall_s"], row["main_cpu_s"] = best(os.path.join(REFERENCE, "conformod"),
                                                           ["module", path, "--json"] + extra)
        rows.append(row)
    reference = None
    if REFERENCE:
        path = os.path.join(tmp, "torus.obj")
        subprocess.run([CLI, "generate", "torus", path, "-n", "320"], check=True, capture_output=True)
        ref_doc, ref_wall, ref_cpu = best(os.path.join(REFERENCE, "conformod"), ["module", path, "--json"])
        doc, wall, cpu = best(CLI, ["module", path, "--json"])
        reference = {"case": "torus (51K vertices), main vs this build", "main_wall_s": ref_wall, "main_cpu_s": ref_cpu,
                     "wall_s": wall, "cpu_s": cpu, "tau_im_main": ref_doc["tau"]["im"], "tau_im": doc["tau"]["im"]}
    result = {"load_average": os.getloadavg(), "rows": rows, "reference": reference}
    os.makedirs(os.path.dirname(OUT) or ".", exist_ok=True)
    with open(OUT, "w") as f:
        json.dump(result, f, indent=1)
    print(f"load average {result['load_average'][0]:.1f}\n")
    print("| case | genus | vertices | wall s | CPU s | main CPU s | target s | P2 CPU s | bracket width P1 / P2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        main_cpu = f"{r['main_cpu_s']:.3f}" if "main_cpu_s" in r else "-"
        print(f"| {r['case']} | {r['genus']} | {r['vertices']} | {r['wall_s']:.3f} | {r['cpu_s']:.3f} | {main_cpu} | "
              f"{r['target_s']} | {r['p2_cpu_s']:.3f} | {r['width']:.3g} / {r['p2_width']:.3g} |")
    if reference:
        print(f"\nyardstick: {reference['case']}: main {reference['main_wall_s']:.3f} s wall / "
              f"{reference['main_cpu_s']:.3f} s CPU, this build {reference['wall_s']:.3f} / {reference['cpu_s']:.3f}; "
              f"Im tau {reference['tau_im_main']:.12g} vs {reference['tau_im']:.12g}")


if __name__ == "__main__":
    main()
