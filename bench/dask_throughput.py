#!/usr/bin/env python3
"""Throughput and per-file CPU of distributed indexing against local threads, on the same corpus in one run:
`conformod index add DB FILES --jobs 2`, then
`conformod index add DB FILES --scheduler ADDR` on a LocalCluster of 2 single-threaded worker processes started
with conformod.dask.WORKER_CONFIG (or, `--paths default`, with Dask's default settings).

CPU accounting, robust to other load on the machine (wall-clock time is not): every process of a path is measured,
user + system CPU seconds. Local: the CLI process. Dask: the CLI and the Python client it execs (children of this
script), the two worker processes (psutil), and the scheduler and nannies (they run in this script's process, which
otherwise sleeps in waitpid). Both paths do the same work per file: the client hashes it and commits its row (one
SQLite transaction), the computation reads it, hashes it and computes its descriptor (in the CLI's threads, or in a
worker). Reported per file: all the path's CPU / files, and (run - the fixed CPU of re-running the same command,
when every file is unchanged and nothing is computed) / files, split for Dask into the tasks' own thread CPU (summed
inside the workers around compute_entry) and the rest: the client beyond its fixed cost, the workers outside their
tasks, the scheduler and nannies. The Dask daemons also burn CPU per wall-clock second whatever the tasks do
(heartbeats, event-loop ticks, monitors): that rate is measured on the idle cluster for 10 s just before its run.

    PYTHONPATH=build/python python3 bench/dask_throughput.py build/conformod [--files 200] [--grid 140] [--json OUT]
"""
import argparse
import importlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

import conformod as cm
import conformod.dask as cd


def own_cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def make_corpus(folder, n, grid):
    files = []
    rng = np.random.default_rng(7)
    for k in range(n):
        g = cm.rectangle(1.0, 0.5 + 0.005 * k, grid, grid)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        path = os.path.join(folder, f"mesh{k:04d}.obj")
        cm.write_obj(path, g.V @ Q.T, g.F)
        files.append(path)
    return files


def install_task_timer():
    """On a worker: wrap conformod.dask.compute_entry (the task the client submits by name) to add up the task's own
    thread CPU seconds, i.e. the conformod computation (hash, read, solve) without any of Dask's work."""
    import conformod.dask as m
    if not hasattr(m, "_bench_task_cpu"):
        m._bench_task_cpu, original = [0.0], m.compute_entry

        def timed(*args, **kwargs):
            t0 = time.thread_time()
            try:
                return original(*args, **kwargs)
            finally:
                m._bench_task_cpu[0] += time.thread_time() - t0
        m.compute_entry = timed


def task_cpu():
    import conformod.dask as m
    return m._bench_task_cpu[0]


class Cluster:
    """A LocalCluster of 2 single-threaded worker processes and the CPU seconds of all its processes."""

    def __init__(self, config):
        import dask
        import distributed
        import psutil
        with dask.config.set(config):
            self.cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                    dashboard_address=None, silence_logs=40)
        with distributed.Client(self.cluster, set_as_default=False) as c:
            self.workers = [psutil.Process(pid) for pid in c.run(os.getpid).values()]
            c.run(importlib.import_module, "conformod.dask")  # each worker's one-time import, before measuring
            c.run(install_task_timer)
        self.distributed = distributed
        self.address = self.cluster.scheduler_address

    def cpu(self):
        """(workers, scheduler + nannies, inside the tasks) CPU seconds so far."""
        workers = sum(p.cpu_times().user + p.cpu_times().system for p in self.workers)
        with self.distributed.Client(self.cluster, set_as_default=False) as c:
            tasks = sum(c.run(task_cpu).values())
        return workers, own_cpu(), tasks

    def idle_rate(self, seconds=10.0):
        w0, s0, _ = self.cpu()
        t0 = time.monotonic()
        time.sleep(seconds)
        w1, s1, _ = self.cpu()
        return ((w1 - w0) + (s1 - s0)) / (time.monotonic() - t0)

    def close(self):
        self.cluster.close()


def run_cli(cli, db, files, extra, env, cluster=None):
    """One `index add` run: (wall s, CPU s by process group, CPU s inside the tasks, summary)."""
    c0 = children_cpu()
    k0 = cluster.cpu() if cluster else (0.0, 0.0, 0.0)
    t0 = time.monotonic()
    out = subprocess.run([cli, "index", "add", db, *files, *extra, "--json"], env=env, capture_output=True, text=True)
    seconds = time.monotonic() - t0
    k1 = cluster.cpu() if cluster else (0.0, 0.0, 0.0)
    if out.returncode != 0:
        raise SystemExit(f"{extra}: exit {out.returncode}: {out.stderr}")
    cpu = {"client": children_cpu() - c0, "workers": k1[0] - k0[0], "scheduler": k1[1] - k0[1]}
    return seconds, cpu, k1[2] - k0[2], json.loads(out.stdout)


#: --paths key -> (name, Dask config or None for the local CLI)
PATHS = {
    "local": ("index add --jobs 2", None),
    "default": ("Dask, 2 local workers, Dask's default settings", {}),
    "quiet": ("Dask, 2 local workers, WORKER_CONFIG", cd.WORKER_CONFIG),
}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cli", help="the conformod executable")
    p.add_argument("--files", type=int, default=200)
    p.add_argument("--grid", type=int, default=140, help="grid cells per side ((grid+1)^2 vertices; 140: 19,881)")
    p.add_argument("--json", help="write the results here")
    p.add_argument("--paths", default="local,quiet", help="comma-separated, of: " + ", ".join(PATHS))
    args = p.parse_args()
    # The workers get the process settings the conformod executable gives itself (WORKER_PROCESS_ENVIRONMENT; with
    # WORKER_CONFIG the nannies set them too, but Dask's default settings do not).
    for key, value in cd.WORKER_PROCESS_ENVIRONMENT.items():
        os.environ.setdefault(key, value)
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(cm.__file__)))
    results = {"files": args.files, "vertices": (args.grid + 1) ** 2, "load_average_start": os.getloadavg(),
               "paths": {}}
    with tempfile.TemporaryDirectory(prefix="conformod-throughput-") as folder:
        files = make_corpus(folder, args.files, args.grid)
        print(f"{len(files)} meshes of {results['vertices']} vertices", file=sys.stderr)
        for k, key in enumerate(args.paths.split(",")):
            name, config = PATHS[key]
            cluster = Cluster(config) if config is not None else None
            extra = ["--scheduler", cluster.address] if cluster else ["--jobs", "2"]
            idle = cluster.idle_rate() if cluster else 0.0
            db = os.path.join(folder, f"bench{k}.db")
            load = os.getloadavg()[0]
            seconds, cpu, in_tasks, s = run_cli(args.cli, db, files, extra, env, cluster)
            assert s["added"] == len(files), s
            # The same command again: every file is unchanged, nothing is computed: the path's fixed cost
            # (process start-up, Python and Dask imports, connecting, hashing the files, the SQLite look-ups).
            _, fixed, _, again = run_cli(args.cli, db, files, extra, env, cluster)
            assert again["unchanged"] == len(files), again
            if cluster:
                cluster.close()
            n = len(files)
            total, fixed_total = sum(cpu.values()), sum(fixed.values())
            r = {"seconds": seconds, "files_per_s": n / seconds, "cpu_s": cpu, "fixed_cpu_s": fixed,
                 "cpu_s_per_file": total / n, "cpu_s_per_file_beyond_fixed": (total - fixed_total) / n,
                 "idle_cpu_s_per_wall_s": idle, "load_average": [load, os.getloadavg()[0]]}
            if cluster:
                r["task_cpu_s_per_file"] = in_tasks / n
                r["dask_cpu_s_per_file"] = {
                    "client beyond its fixed cost": (cpu["client"] - fixed["client"]) / n,
                    "workers outside the tasks": (cpu["workers"] - fixed["workers"] - in_tasks) / n,
                    "scheduler and nannies": (cpu["scheduler"] - fixed["scheduler"]) / n}
            results["paths"][name] = r
            print(f"  {name}: {seconds:.1f} s ({n / seconds:.2f} files/s), CPU {cpu}, fixed {fixed_total:.2f}, "
                  f"idle {idle:.3f} CPU s/s, load {load:.1f} -> {os.getloadavg()[0]:.1f}", file=sys.stderr)
    results["load_average_end"] = os.getloadavg()
    local = [(name, r) for name, r in results["paths"].items() if name.startswith("index add")]
    print(f"{args.files} meshes x {results['vertices']} vertices, one run; load average "
          f"{results['load_average_start'][0]:.1f} at the start, {results['load_average_end'][0]:.1f} at the end\n")
    print("| path | load | wall s | files/s | CPU s: client / workers / scheduler+nannies | fixed CPU s | CPU s per file "
          "| beyond fixed | " + " | ".join(f"vs {name}" for name, _ in local) + " |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|" + "---:|" * len(local))
    for name, r in results["paths"].items():
        c = r["cpu_s"]
        vs = " | ".join(f"{100 * (r['cpu_s_per_file_beyond_fixed'] / b['cpu_s_per_file_beyond_fixed'] - 1):+.1f} % "
                        f"({100 * (r['cpu_s_per_file'] / b['cpu_s_per_file'] - 1):+.1f} %)" for _, b in local)
        print(f"| {name} | {r['load_average'][0]:.1f} | {r['seconds']:.1f} | {r['files_per_s']:.2f} | "
              f"{c['client']:.1f} / {c['workers']:.1f} / {c['scheduler']:.1f} | {sum(r['fixed_cpu_s'].values()):.2f} | "
              f"{r['cpu_s_per_file']:.4f} | {r['cpu_s_per_file_beyond_fixed']:.4f} | {vs} |")
    print("\n(vs: CPU per file beyond the fixed cost against that path's, and in brackets the whole runs')\n")
    for name, r in results["paths"].items():
        if "task_cpu_s_per_file" in r:
            parts = ", ".join(f"{part} {1000 * v:.1f}" for part, v in r["dask_cpu_s_per_file"].items())
            print(f"{name}: in the tasks {r['task_cpu_s_per_file']:.4f} CPU s per file; the rest, ms per file: {parts}; "
                  f"idle cluster {r['idle_cpu_s_per_wall_s']:.3f} CPU s per wall second")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
