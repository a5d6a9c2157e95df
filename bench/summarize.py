#!/usr/bin/env python3
"""Markdown tables (medians) from the Google Benchmark JSON written by scripts/run-bench.sh.

Usage: summarize.py bench_solver.json bench_module.json > RESULTS.md
"""
import json
import sys

UNIT_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def medians(path):
    """{run_name: record} for the median aggregates of one JSON file (missing file: {})."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}, {}
    out = {}
    for b in data.get("benchmarks", []):
        if b.get("aggregate_name") == "median" and "error_occurred" not in b:
            out[b["run_name"].split("/iterations:")[0]] = b
    return out, data.get("context", {})


def ms(record):
    return record["real_time"] * UNIT_TO_MS[record.get("time_unit", "ns")]


def solver_table(runs):
    variants = ["library", "stock_openmp", "stock_cholmod", "metis", "simplicial", "eigen_ldlt"]
    phases = ["analyse", "factor_first", "factor", "solve"]
    lines = []
    for size in ("365", "707"):
        rows = []
        for v in variants:
            cells = [runs.get(f"grid/{v}/{p}/{size}") for p in phases]
            if not any(cells):
                continue
            first = next(c for c in cells if c)
            text = [f"{ms(c):.0f}" if c else "–" for c in cells]
            regions = cells[2]["inlined_regions"] if cells[2] else 0
            rows.append(f"| {v} | {' | '.join(text)} | {regions:.0f} | {first.get('threads', 0):.0f} |")
        if rows:
            n = int(size) ** 2
            lines += [f"Grid Laplacian {size}² = {n:,} unknowns (median ms):", "",
                      "| variant | analyse | first factor | refactor | solve | inlined regions / factor | threads |",
                      "|---|---:|---:|---:|---:|---:|---:|", *rows, ""]
    return lines


def module_table(runs):
    rows = []
    for name, r in sorted(runs.items(), key=lambda kv: kv[1].get("vertices", 0)):
        if not name.startswith("module_process/"):
            continue
        mesh = "/".join(name.split("/")[1:3])
        rows.append(
            f"| {mesh} | {r.get('label', '')} | {r.get('vertices', 0):,.0f} | {r.get('read_s', 0):.3f} | "
            f"{r.get('clean_s', 0):.3f} | {r.get('analyze_s', 0):.3f} | {r.get('factor_s', 0):.3f} | "
            f"{r.get('backsolve_s', 0):.3f} | {r.get('solve_s', 0):.3f} | {r.get('cli_total_s', 0):.3f} | "
            f"{ms(r) / 1e3:.3f} | {r.get('module', 0):.6g} [{r.get('bound_lo', 0):.6g}, {r.get('bound_hi', 0):.6g}] |")
    if not rows:
        return []
    return ["`conformod module MESH --corners auto --json`, median over runs (seconds; phases from timings_s and "
            "solver of the CLI's JSON; process = wall time of the whole process):", "",
            "| mesh | method | vertices | read | clean | analyse | factor | backsolve | solve (all) | total (CLI) "
            "| process | module [bounds] |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|", *rows, ""]


def main():
    solver, ctx = medians(sys.argv[1]) if len(sys.argv) > 1 else ({}, {})
    module, ctx2 = medians(sys.argv[2]) if len(sys.argv) > 2 else ({}, {})
    ctx = ctx or ctx2
    print("# Benchmark results", "")
    if ctx:
        print(f"{ctx.get('date', '')}, {ctx.get('host_name', '')}: {ctx.get('num_cpus', '?')} CPUs at "
              f"{ctx.get('mhz_per_cpu', '?')} MHz, load average {ctx.get('load_avg', [])} at start.", "")
    for line in solver_table(solver) + module_table(module):
        print(line)


if __name__ == "__main__":
    main()
