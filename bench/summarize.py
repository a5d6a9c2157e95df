#!/usr/bin/env python3
"""Markdown tables (medians) from the Google Benchmark JSON written by scripts/run-bench.sh.

Usage: summarize.py bench_solver.json bench_module.json [LABEL=other_module.json ...] > RESULTS.md
(LABEL=...: whole-process runs of another build, e.g. before=old.json, listed beside this build's.)
"""
import json
import sys

UNIT_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def medians(path):
    """{run_name: median record, with the min aggregate's record under "min"} for one JSON file."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}, {}
    out, low = {}, {}
    for b in data.get("benchmarks", []):
        if "error_occurred" in b:
            continue
        key = b["run_name"].split("/iterations:")[0]
        if b.get("aggregate_name") == "median":
            out[key] = b
        elif b.get("aggregate_name") == "min":
            low[key] = b
    for key, b in out.items():
        b["min"] = low.get(key, b)
    return out, data.get("context", {})


def ms(record):
    return record["real_time"] * UNIT_TO_MS[record.get("time_unit", "ns")]


def solver_table(runs):
    variants = ["library", "stock_openmp", "parallel_blas", "stock_cholmod", "metis", "simplicial", "eigen_ldlt"]
    phases = ["analyse", "factor_first", "factor", "solve"]
    lines = []
    for size in ("365", "707"):
        rows = []
        for v in variants:
            cells = [runs.get(f"grid/{v}/{p}/{size}") for p in phases]
            if not any(cells):
                continue
            text = [f"{ms(c):.0f} ({ms(c['min']):.0f})" if c else "–" for c in cells]
            regions = cells[2]["inlined_regions"] if cells[2] else 0
            rows.append(f"| {v} | {' | '.join(text)} | {regions:,.0f} |")
        if rows:
            n = int(size) ** 2
            lines += [f"Grid Laplacian {size}² = {n:,} unknowns, ms: median (fastest) of the repetitions.", "",
                      "| variant | analyse | first factor | refactor | solve | OpenMP regions inlined per factorization |",
                      "|---|---:|---:|---:|---:|---:|", *rows, ""]
    return lines


def module_table(sets):
    """sets: [(label, runs)]; rows sorted by mesh size, then by label."""
    rows = []
    for label, runs in sets:
        for name, r in runs.items():
            kind = name.split("/")[0]
            if not kind.startswith("module_process"):
                continue
            build = label + (", small pages" if kind.endswith("_small_pages") else "")
            rows.append((r.get("vertices", 0), build, "/".join(name.split("/")[1:3]), r))
    if not rows:
        return []
    lines = ["`conformod module MESH --corners auto --json`, median over runs, seconds. Phases from the CLI's JSON "
             "(timings_s, solver); process = wall time of the whole process, median (fastest). Small pages: the same "
             "CLI run with CONFORMOD_HUGE_PAGES=0 (no huge-page malloc re-exec), interleaved in the same run.", "",
             "| mesh | build | method | vertices | read | clean | analyse | factor (all) | backsolve | solve (all) "
             "| total (CLI) | process | module [bounds] |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for _, build, mesh, r in sorted(rows, key=lambda t: (t[0], t[2], t[1])):
        lines.append(
            f"| {mesh} | {build} | {r.get('label', '')} | {r.get('vertices', 0):,.0f} | {r.get('read_s', 0):.3f} | "
            f"{r.get('clean_s', 0):.3f} | {r.get('analyze_s', 0):.3f} | {r.get('factor_s', 0):.3f} | "
            f"{r.get('backsolve_s', 0):.3f} | {r.get('solve_s', 0):.3f} | {r.get('cli_total_s', 0):.3f} | "
            f"**{ms(r) / 1e3:.3f}** ({ms(r['min']) / 1e3:.3f}) | {r.get('module', 0):.6g} [{r.get('bound_lo', 0):.6g}, {r.get('bound_hi', 0):.6g}] |")
    return lines + [""]


def main():
    solver, ctx = medians(sys.argv[1]) if len(sys.argv) > 1 else ({}, {})
    module, ctx2 = medians(sys.argv[2]) if len(sys.argv) > 2 else ({}, {})
    sets = [("this build", module)]
    for extra in sys.argv[3:]:
        label, _, path = extra.partition("=")
        sets.append((label, medians(path)[0]))
    ctx = ctx or ctx2
    print("# Benchmark results", "")
    if ctx:
        print(f"{ctx.get('date', '')}, {ctx.get('host_name', '')}: {ctx.get('num_cpus', '?')} CPUs at "
              f"{ctx.get('mhz_per_cpu', '?')} MHz, load average {ctx.get('load_avg', [])} at start.", "")
    for line in solver_table(solver) + module_table(sets):
        print(line)


if __name__ == "__main__":
    main()
