"""Distributed indexing on a Dask cluster: the workers compute descriptors, this process writes the index.

    import conformod.dask
    conformod.dask.index_add("shapes.db", paths, scheduler="tcp://10.0.0.5:8786", label="face")

    python3 -m conformod.dask shapes.db scans/*.obj --scheduler tcp://10.0.0.5:8786     # the same from a shell
    conformod index add shapes.db scans/*.obj --scheduler tcp://10.0.0.5:8786          # the CLI runs the line above

Each file is one task running ``conformod.index_entry`` (the C++ computation of ``conformod index add``) on a
worker, on the file's absolute path (shared storage) or on its bytes shipped by the client (``ship_bytes``).
The client keeps at most ``in_flight`` tasks submitted, consumes them with ``as_completed`` and is the only
writer of the SQLite file: ``Index.prepare`` (hash; skip what is already indexed) before submitting, and
``Index.commit`` (one transaction per file, ``index add``'s rules) as each result arrives. So a killed client
loses at most the files in flight, a re-run resumes by content hash, a bad file becomes an error row naming it,
and a task whose worker dies is rescheduled by the scheduler on another worker (its result arrives once).
"""
import argparse
import os
import signal
import sys
import tempfile
import time

import conformod

EXIT_USAGE = 2  #: a flag or argument the command cannot use (as the CLI's usage errors)
EXIT_CLUSTER = 6  #: the scheduler cannot be reached, or Dask's distributed package is missing


#: Process settings of a worker, i.e. what the ``conformod`` executable runs with: the solver tuning on
#: (CONFORMOD_SOLVER_TUNING=1, which also makes ``import conformod`` load the module's build with the OpenMP
#: interposer, so CHOLMOD's OpenMP regions run inline as in the CLI: without it a 20K-vertex file cost a worker
#: 2.3x the CPU, its thread plus libgomp's team of 4 spinning on 2 cores; docs/performance.md "Solver tuning"), serial OpenBLAS
#: and glibc's huge-page malloc (cli/main.cpp; 1.2-1.7x without, docs/performance.md), and one OpenMP thread: a
#: single-threaded worker process is meant to use one core.
WORKER_PROCESS_ENVIRONMENT = {
    "CONFORMOD_SOLVER_TUNING": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "GLIBC_TUNABLES": "glibc.malloc.hugetlb=1",
}

#: Dask settings for a cluster that runs conformod tasks (long, CPU-bound, few): the statistical profiler off (it
#: samples every worker thread's stack every 10 ms), and the event-loop tick, memory and system monitors polled
#: 50-10x less often. Measured here (bench/dask_throughput.py), an idle LocalCluster of 2 workers used 0.12 CPU s
#: per wall second with Dask's defaults and 0.02 with these; that background is paid per second, not per task.
#: The nannies start their workers with WORKER_PROCESS_ENVIRONMENT (in place of Dask's pre-spawn environment, whose
#: MALLOC_TRIM_THRESHOLD_=65536 _tune_worker_malloc would undo anyway); variables already set in the nanny's
#: environment win (Dask's rule), so CONFORMOD_SOLVER_TUNING=0 there still runs the stock solver.
#: Apply with ``dask.config.set(WORKER_CONFIG)`` before starting a LocalCluster (whose nannies live in the calling
#: process: Dask sets these variables in its environment too), or as environment variables
#: (``worker_environment()``) for ``dask scheduler`` / ``dask worker``.
WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.nanny.pre-spawn-environ": WORKER_PROCESS_ENVIRONMENT,
}


def worker_environment():
    """Environment variables for ``dask scheduler`` / ``dask worker`` processes: WORKER_PROCESS_ENVIRONMENT plus
    the rest of WORKER_CONFIG in Dask's ``DASK_...`` form."""
    env = dict(WORKER_PROCESS_ENVIRONMENT)
    for key, value in WORKER_CONFIG.items():
        if not isinstance(value, dict):
            env["DASK_" + "__".join(part.upper().replace("-", "_") for part in key.split("."))] = str(value)
    return env


class ClusterUnavailable(RuntimeError):
    """The Dask scheduler cannot be reached (nothing was written), or distributed is not installed."""


_worker_malloc_tuned = False


def _tune_worker_malloc():
    """Undo Dask's MALLOC_TRIM_THRESHOLD_=65536 (distributed.nanny.pre-spawn-environ) in this worker process.

    That setting makes glibc give freed memory back to the kernel at once and turns off malloc's dynamic mmap
    threshold, so every solve faults its matrices in again page by page: measured here, the worker's CPU time per
    20K-vertex file was 1.7-1.9x that of the same computation with glibc's defaults. Large trim and mmap
    thresholds keep the freed blocks for the next file (a worker process computes one file after another)."""
    global _worker_malloc_tuned
    if _worker_malloc_tuned:
        return
    _worker_malloc_tuned = True
    try:
        import ctypes
        libc = ctypes.CDLL("libc.so.6")
        M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
        libc.mallopt(M_TRIM_THRESHOLD, 1 << 30)
        libc.mallopt(M_MMAP_THRESHOLD, 32 << 20)  # glibc's largest dynamic threshold on 64-bit
    except (OSError, AttributeError):
        pass  # not glibc: nothing to undo


def compute_entry(open_path, corners, refine_to, max_vertices, data=None, error_estimate=True):
    """The task a worker runs: one file's index row as a dict (never raises for a bad file).

    With ``data`` (the file's bytes, shipped by the client) the worker computes from a private temporary copy
    with the same file name, and the row names ``open_path`` as if it had read it there."""
    _tune_worker_malloc()
    if data is None:
        return conformod.index_entry(open_path, corners=corners, refine_to=refine_to, max_vertices=max_vertices,
                                     error_estimate=error_estimate)
    with tempfile.TemporaryDirectory(prefix="conformod-") as folder:
        copy = os.path.join(folder, os.path.basename(open_path))
        with open(copy, "wb") as f:
            f.write(data)
        entry = conformod.index_entry(copy, corners=corners, refine_to=refine_to, max_vertices=max_vertices,
                                        error_estimate=error_estimate)
    entry["path"] = open_path
    if "error" in entry:
        entry["error"]["message"] = entry["error"]["message"].replace(copy, open_path)
    return entry


def _failed_task_entry(task, error):
    """Error row for a task that raised on the cluster (e.g. KilledWorker): no content hash, so a re-run retries."""
    return {"path": task.open_path, "content_hash": None, "bytes": 0, "request": "", "status": "error",
            "vertices": 0, "faces": 0, "timings_s": {"read": 0.0, "solve": 0.0, "total": 0.0},
            "version": conformod.__version__, "added_at": "",
            "error": {"kind": "internal", "message": f"{task.path}: task failed on the cluster: "
                                                     f"{type(error).__name__}: {error}"}}


class _Progress:
    """done / failed / in flight and files/s on stderr: in place on a terminal, a line every few seconds else."""

    def __init__(self, total, enabled):
        self.total, self.enabled = total, enabled
        self.tty = enabled and sys.stderr.isatty()
        self.interval = 0.5 if self.tty else 5.0
        self.t0 = self.last = time.monotonic()
        self.done = self.failed = 0

    def show(self, in_flight, final=False):
        now = time.monotonic()
        if not self.enabled or (not final and now - self.last < self.interval):
            return
        self.last = now
        rate = self.done / max(now - self.t0, 1e-9)
        line = (f"conformod: [{self.done}/{self.total}] {self.done} done, {self.failed} failed, {in_flight} in flight, "
                f"{rate:.1f} files/s")
        if self.tty:
            sys.stderr.write("\r\033[K" + line + ("\n" if final else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def connect(scheduler, timeout=10.0):
    """A distributed.Client for ``scheduler`` (tcp://HOST:PORT). \\raise ClusterUnavailable."""
    try:
        from distributed import Client
    except ImportError as e:
        raise ClusterUnavailable(f"Dask's distributed package is not installed ({e}); "
                                 "install python3-distributed (scripts/install-deps.sh)") from None
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise ClusterUnavailable(f"{scheduler}: cannot reach the Dask scheduler ({type(e).__name__}: {e})") from None


def index_add(db, files, scheduler=None, *, client=None, label=None, corners_file=None, refine_to=0.0,
              max_vertices=3_000_000, in_flight=None, ship_bytes=False, progress=True, connect_timeout=10.0,
              error_estimate=True):
    """Indexes ``files`` into the shape index ``db`` on a Dask cluster; returns ``index add --json``'s summary.

    scheduler: ``tcp://HOST:PORT`` (or pass a ``distributed.Client`` as ``client``). The cluster is reached
    before the index is opened, so an unreachable scheduler raises ClusterUnavailable with ``db`` untouched.
    label / corners_file (a path or conformod.CornersFile) / refine_to / max_vertices / error_estimate: as Index.add.
    in_flight: most tasks submitted at once (default 4 per worker thread, at least 8): client memory stays flat
    however many files there are. ship_bytes: send each file's bytes to the worker (no shared storage needed);
    otherwise workers open the absolute paths. progress: stderr progress lines.
    KeyboardInterrupt stops submitting; the committed rows stay and a re-run resumes."""
    if refine_to < 0:
        raise conformod.InvalidRequestError("refine_to must be positive")
    if isinstance(corners_file, (str, os.PathLike)):
        corners_file = conformod.CornersFile.read(os.fspath(corners_file))
    files = [os.fspath(f) for f in files]
    own_client = client is None
    if own_client:
        client = connect(scheduler, connect_timeout)
    from distributed import as_completed

    t0 = time.monotonic()
    outcomes = [None] * len(files)
    counts = dict(added=0, updated=0, unchanged=0, relabelled=0, failed=0)
    shown = _Progress(len(files), progress)
    pending = {}
    cancelled = False

    def record(i, outcome):
        outcomes[i] = outcome
        counts[outcome["status"]] += 1
        shown.done += 1
        shown.failed += outcome["status"] == "failed"
        shown.show(len(pending))

    try:
        if in_flight is None:
            threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
            in_flight = max(8, 4 * threads)
        with conformod.Index(db) as index:
            ac = as_completed(loop=client.loop)
            queue = iter(enumerate(files))
            # Files whose content is already in flight wait for it (then they are Unchanged, as in a serial
            # run: the first path in input order is the one stored), instead of being computed twice.
            leaders, followers, again = {}, {}, []

            def submit_more():
                while len(pending) < in_flight:
                    item = again.pop() if again else next(queue, None)
                    if item is None:
                        return
                    i, path = item
                    started = time.monotonic()
                    task = index.prepare(path, label=label, corners_file=corners_file, refine_to=refine_to,
                                         max_vertices=max_vertices, error_estimate=error_estimate)
                    if task.done is not None:
                        record(i, task.done)
                        continue
                    content = (task.content_hash, task.corners) if task.readable else None
                    if content in leaders:
                        followers.setdefault(content, []).append(item)
                        continue
                    data = None
                    if ship_bytes:
                        if not task.readable:  # nothing to ship: the error row, computed here
                            record(i, index.commit(task, conformod.index_entry(path)))
                            continue
                        with open(task.open_path, "rb") as f:
                            data = f.read()
                    future = client.submit(compute_entry, task.open_path, task.corners, task.refine_to,
                                           task.max_vertices, data, task.error_estimate, pure=False)
                    pending[future] = (i, task, started, content)
                    if content is not None:
                        leaders[content] = future
                    ac.add(future)

            submit_more()
            for future in ac:
                i, task, started, content = pending.pop(future)
                try:
                    entry = future.result()
                except Exception as error:  # noqa: BLE001 -- any failure on the cluster becomes this file's row
                    entry = _failed_task_entry(task, error)
                future.release()
                outcome = index.commit(task, entry)
                outcome["seconds"] = time.monotonic() - started
                record(i, outcome)
                if content is not None:
                    leaders.pop(content, None)
                    again.extend(reversed(followers.pop(content, [])))
                submit_more()
    except KeyboardInterrupt:
        cancelled = True
        for future in pending:
            future.cancel()
    finally:
        shown.show(len(pending), final=True)
        if own_client:
            client.close()
    summary = {"files": [o for o in outcomes if o is not None], **counts, "cancelled": cancelled,
               "seconds": time.monotonic() - t0, "scheduler": scheduler or client.scheduler.address}
    return summary


def _exit_code(error):
    """The CLI's exit codes (docs/cli.md): 2 usage, 3 bad file, 4 topology/request, 5 numerical, 6 cluster."""
    if isinstance(error, ClusterUnavailable):
        return EXIT_CLUSTER
    if getattr(error, "kind", None) == "invalid_value":
        return EXIT_USAGE
    return {conformod.InvalidInputError: 3, conformod.TopologyError: 4,
            conformod.InvalidRequestError: 4, conformod.NumericalError: 5}.get(type(error), 1)


def main(argv=None):
    """``python3 -m conformod.dask DB FILES... --scheduler tcp://HOST:PORT``: ``conformod index add`` on a cluster."""
    p = argparse.ArgumentParser(prog="conformod-dask", description=main.__doc__)
    p.add_argument("db", metavar="DB", help="index file (created if missing)")
    p.add_argument("files", metavar="MESH", nargs="+", help="mesh files")
    p.add_argument("--scheduler", required=True, help="Dask scheduler address, tcp://HOST:PORT")
    p.add_argument("--label", help="label stored with every file of this batch")
    p.add_argument("--corners-file", help="per-file quadrilateral corners (as `conformod index add`)")
    p.add_argument("--refine-to", type=float, default=0.0, help="refine every bracket to this relative width")
    p.add_argument("--max-vertices", type=int, default=3_000_000, help="vertex limit for --refine-to")
    p.add_argument("--in-flight", type=int, default=None, help="most tasks submitted at once (default 4 per thread)")
    p.add_argument("--ship-bytes", action="store_true", help="send file bytes to the workers (no shared storage)")
    p.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach the scheduler (default 10)")
    p.add_argument("--no-error-estimate", action="store_true",
                   help="circle domains: skip the error estimate (as `conformod index add`)")
    p.add_argument("--json", action="store_true", help="print the per-file outcomes as JSON")
    args = p.parse_args(argv)
    if args.in_flight is not None and args.in_flight < 1:
        p.error("--in-flight must be at least 1")
    if args.refine_to < 0:
        print("conformod: error: --refine-to must be positive", file=sys.stderr)
        return EXIT_USAGE
    # SIGTERM stops like Ctrl-C: no new task, committed rows stay.
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    try:
        s = index_add(args.db, args.files, args.scheduler, label=args.label, corners_file=args.corners_file,
                      refine_to=args.refine_to, max_vertices=args.max_vertices, in_flight=args.in_flight,
                      ship_bytes=args.ship_bytes, connect_timeout=args.connect_timeout,
                      error_estimate=not args.no_error_estimate)
    except (conformod.Error, ClusterUnavailable) as e:
        print(f"conformod: error: {e}", file=sys.stderr)
        return _exit_code(e)
    if args.json:
        import json
        print(json.dumps(s, indent=2))
    else:
        print(f"indexed {len(s['files'])} of {len(args.files)} files in {s['seconds']:.3g} s (dask {s['scheduler']}): "
              f"{s['added']} added, {s['updated']} updated, {s['unchanged']} unchanged, {s['relabelled']} relabelled, "
              f"{s['failed']} failed")
    if s["cancelled"]:
        print(f"conformod: error: interrupted: {len(s['files'])} of {len(args.files)} files indexed and committed; "
              "run the same command again to resume", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    # Run the module under its package name, so that the task function pickles by reference (conformod.dask).
    from conformod.dask import main as _main

    sys.exit(_main())
