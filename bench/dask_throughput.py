#!/usr/bin/env python3
"""Throughput of distributed indexing against local threads, on the same corpus in one run:
`conformod index add DB FILES --jobs 2` and `conformod index add DB FILES --scheduler ADDR` with a LocalCluster of
2 single-threaded worker processes on this machine (the whole CLI process timed, fresh index each time, the two
paths interleaved `--repeats` times). Dask overhead per task = (t_dask - t_local) / t_local in wall-clock time,
and, robust to other load on the machine, in CPU time: the CPU seconds of every process of each path (the CLI
process; for Dask also the client it execs, the two workers and the scheduler) per file.

    PYTHONPATH=build/python python3 bench/dask_throughput.py build/conformod [--files 200] [--grid 140] [--json OUT]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import conformod as cm


def worker_cpu():
    """CPU seconds (user + system) of the calling process (run on each worker with Client.run)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cli", help="the conformod executable")
    p.add_argument("--files", type=int, default=200)
    p.add_argument("--grid", type=int, default=140, help="grid cells per side ((grid+1)^2 vertices; 140: 19,881)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--json", help="write the results here")
    args = p.parse_args()
    import distributed
    from distributed import LocalCluster

    with tempfile.TemporaryDirectory(prefix="conformod-throughput-") as folder:
        files = []
        rng = np.random.default_rng(7)
        for k in range(args.files):
            g = cm.rectangle(1.0, 0.5 + 0.005 * k, args.grid, args.grid)
            Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            path = os.path.join(folder, f"mesh{k:04d}.obj")
            cm.write_obj(path, g.V @ Q.T, g.F)
            files.append(path)
        vertices = (args.grid + 1) ** 2
        print(f"{len(files)} meshes of {vertices} vertices", file=sys.stderr)
        env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(cm.__file__)))
        times = {"local --jobs 2": [], "dask, 2 local workers": []}
        cpu = {"local --jobs 2": [], "dask, 2 local workers": []}
        fixed = {"local --jobs 2": [], "dask, 2 local workers": []}
        # The workers get the process settings the conformod executable gives itself (cli/main.cpp): serial
        # OpenBLAS and glibc's huge-page malloc. Without them a worker computes 1.2-1.7x slower (README).
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        os.environ.setdefault("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1")
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=40) as cluster:
            for r in range(args.repeats):
                for name, extra in (("local --jobs 2", ["--jobs", "2"]),
                                    ("dask, 2 local workers", ["--scheduler", cluster.scheduler_address])):
                    db = os.path.join(folder, f"bench{r}_{len(times[name])}_{extra[0][2:]}.db")
                    if extra[0] == "--scheduler":
                        with distributed.Client(cluster, set_as_default=False) as c:
                            workers0 = sum(c.run(worker_cpu).values())
                    self0 = worker_cpu()
                    children0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    t0 = time.monotonic()
                    out = subprocess.run([args.cli, "index", "add", db, *files, *extra, "--json"], env=env,
                                         capture_output=True, text=True)
                    seconds = time.monotonic() - t0
                    children1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    used = (children1.ru_utime + children1.ru_stime) - (children0.ru_utime + children0.ru_stime)
                    if extra[0] == "--scheduler":
                        used += worker_cpu() - self0  # the scheduler runs in this process
                        with distributed.Client(cluster, set_as_default=False) as c:
                            used += sum(c.run(worker_cpu).values()) - workers0
                    cpu[name].append(used)
                    if out.returncode != 0:
                        raise SystemExit(f"{name}: exit {out.returncode}: {out.stderr}")
                    s = json.loads(out.stdout)
                    assert s["added"] == len(files), s
                    # The same command again: every file is unchanged, nothing is computed. Its CPU time is the
                    # path's fixed cost (process start-up, Python and Dask imports, connecting, hashing the files).
                    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    again = subprocess.run([args.cli, "index", "add", db, *files, *extra, "--json"], env=env,
                                           capture_output=True, text=True)
                    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    assert json.loads(again.stdout)["unchanged"] == len(files), again.stdout
                    fixed[name].append((c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime))
                    times[name].append(seconds)
                    print(f"  {name}: {seconds:.2f} s ({len(files) / seconds:.2f} files/s), {used:.1f} CPU s, "
                          f"load {os.getloadavg()[0]:.1f}", file=sys.stderr)
    local, dask = statistics.median(times["local --jobs 2"]), statistics.median(times["dask, 2 local workers"])
    results = {"files": len(files), "vertices": vertices, "seconds": times, "load_average": os.getloadavg(),
               "files_per_s": {"local --jobs 2": len(files) / local, "dask, 2 local workers": len(files) / dask},
               "dask_overhead_per_task": dask / local - 1, "cpu_seconds": cpu,
               "cpu_s_per_file": {k: statistics.median(v) / len(files) for k, v in cpu.items()}}
    results["fixed_cpu_s"] = {k: statistics.median(v) for k, v in fixed.items()}
    per_task = {k: (statistics.median(cpu[k]) - results["fixed_cpu_s"][k]) / len(files) for k in cpu}
    results["cpu_s_per_task_without_fixed_cost"] = per_task
    results["dask_cpu_overhead_per_task"] = per_task["dask, 2 local workers"] / per_task["local --jobs 2"] - 1
    print(f"| path ({len(files)} meshes x {vertices} vertices) | seconds (median of {args.repeats}) | files/s "
          "| CPU s in all | fixed CPU s (re-run, nothing to compute) | CPU s per task without it |")
    print("|---|---:|---:|---:|---:|---:|")
    for name in times:
        t = statistics.median(times[name])
        print(f"| {name} | {t:.2f} | {len(files) / t:.2f} | {statistics.median(cpu[name]):.1f} | "
              f"{results['fixed_cpu_s'][name]:.2f} | {per_task[name]:.4f} |")
    print(f"\nDask overhead per task: {100 * results['dask_overhead_per_task']:+.1f} % wall clock, "
          f"{100 * results['dask_cpu_overhead_per_task']:+.1f} % CPU per task beyond the fixed cost (load average at the end "
          f"{os.getloadavg()[0]:.1f})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
