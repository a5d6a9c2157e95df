#!/usr/bin/env python3
"""Throughput of distributed indexing against local threads, on the same corpus in one run:
`conformod index add DB FILES --jobs 2` and `conformod index add DB FILES --scheduler ADDR` with a LocalCluster of
2 single-threaded worker processes on this machine (the whole CLI process timed, fresh index each time, the two
paths interleaved `--repeats` times). Dask overhead per task = (t_dask - t_local) / t_local.

    PYTHONPATH=build/python python3 bench/dask_throughput.py build/conformod [--files 200] [--grid 140] [--json OUT]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import conformod as cm


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cli", help="the conformod executable")
    p.add_argument("--files", type=int, default=200)
    p.add_argument("--grid", type=int, default=140, help="grid cells per side ((grid+1)^2 vertices; 140: 19,881)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--json", help="write the results here")
    args = p.parse_args()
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
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=40) as cluster:
            for r in range(args.repeats):
                for name, extra in (("local --jobs 2", ["--jobs", "2"]),
                                    ("dask, 2 local workers", ["--scheduler", cluster.scheduler_address])):
                    db = os.path.join(folder, f"bench{r}_{len(times[name])}_{extra[0][2:]}.db")
                    t0 = time.monotonic()
                    out = subprocess.run([args.cli, "index", "add", db, *files, *extra, "--json"], env=env,
                                         capture_output=True, text=True)
                    seconds = time.monotonic() - t0
                    if out.returncode != 0:
                        raise SystemExit(f"{name}: exit {out.returncode}: {out.stderr}")
                    s = json.loads(out.stdout)
                    assert s["added"] == len(files), s
                    times[name].append(seconds)
                    print(f"  {name}: {seconds:.2f} s ({len(files) / seconds:.2f} files/s)", file=sys.stderr)
    local, dask = statistics.median(times["local --jobs 2"]), statistics.median(times["dask, 2 local workers"])
    results = {"files": len(files), "vertices": vertices, "seconds": times, "load_average": os.getloadavg(),
               "files_per_s": {"local --jobs 2": len(files) / local, "dask, 2 local workers": len(files) / dask},
               "dask_overhead_per_task": dask / local - 1}
    print(f"| path ({len(files)} meshes x {vertices} vertices) | seconds (median of {args.repeats}) | files/s |")
    print("|---|---:|---:|")
    for name in times:
        t = statistics.median(times[name])
        print(f"| {name} | {t:.2f} | {len(files) / t:.2f} |")
    print(f"\nDask overhead per task: {100 * results['dask_overhead_per_task']:+.1f} % "
          f"(load average during the run {os.getloadavg()[0]:.1f})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
