"""Distributed indexing on real Dask components started here: a LocalCluster (2 worker processes) for the
fast tests, and a `dask scheduler` with two `dask worker` processes on 127.0.0.1, one SIGKILLed mid-batch.
Every distributed index must equal, row for row, the one `index add --jobs 1` builds."""
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

import conformod as cm

try:
    import dask
    import distributed
    import conformod.dask as cd
except ImportError as e:  # noqa: F841
    if os.environ.get("CI") == "true":
        raise AssertionError(f"CI=true but Dask's distributed package is missing ({e}); run scripts/install-deps.sh")
    raise unittest.SkipTest(f"python3-distributed not installed ({e})")

CLI = os.environ.get("CONFORMOD_CLI", "")
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(cm.__file__)))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_corpus(folder, rectangles=8, n=24):
    """Rectangles of known module (with a corners file), two annuli, a corrupt file, a duplicate copy and a
    missing path: every kind of row `index add` writes."""
    files, lines = [], []
    for k in range(rectangles):
        h = 0.5 + 0.15 * k
        g = cm.rectangle(1.0, h, n, max(2, round(n * h)))
        p = os.path.join(folder, f"rect{k}.obj")
        cm.write_obj(p, g.V, g.F)
        files.append(p)
        lines.append(f"rect{k}.obj\t{','.join(map(str, g.corners))}")
    for k, r2 in enumerate((2.0, 3.0)):
        g = cm.cone_frustum(1.0, r2, 2.5, 24)
        p = os.path.join(folder, f"annulus{k}.obj")
        cm.write_obj(p, g.V, g.F)
        files.append(p)
    with open(os.path.join(folder, "bad.obj"), "w") as f:
        f.write("v 0 0 0\nf 1 2 3\n")
    with open(files[0], "rb") as src, open(os.path.join(folder, "copy_of_rect0.obj"), "wb") as dst:
        dst.write(src.read())
    files += [os.path.join(folder, "bad.obj"), os.path.join(folder, "copy_of_rect0.obj"),
              os.path.join(folder, "missing.obj")]
    lines.append(f"copy_of_rect0.obj\t{lines[0].split()[1]}")  # same content, same request: one row
    corners = os.path.join(folder, "corners.tsv")
    with open(corners, "w") as f:
        f.write("\n".join(lines) + "\n")
    return files, corners


def rows(db, significant=None):
    """The index's rows without what legitimately differs between runs (id, timings, time stamp), by path.
    `significant`: round invariants and bounds (another process may round the last bits differently)."""
    out = {}
    with cm.Index(db, readonly=True) as index:
        for e in index:
            e = {k: v for k, v in e.items() if k not in ("id", "timings_s", "added_at")}
            if significant and "descriptor" in e:
                d = e["descriptor"]
                for key in ("invariants", "uncertainty"):
                    d[key] = [float(f"{x:.{significant}g}") for x in d[key]]
                d["bounds"] = [float(f"{x:.{significant}g}") for x in d["bounds"]] if d["bounds"] else None
                d["quality"] = float(f"{d['quality']:.4g}")
            out[e["path"]] = e
    return out


def committed_rows(db):
    """Rows committed so far (0 before the index exists), read as another process would."""
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
            return c.execute("SELECT COUNT(*) FROM entries").fetchone()[0]
    except sqlite3.Error:
        return 0


def cli(*args, timeout=120):
    return subprocess.run([CLI, *args], capture_output=True, text=True, timeout=timeout)


class LocalClusterIndexing(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.files, cls.corners = write_corpus(cls.tmp.name)
        cls.reference = os.path.join(cls.tmp.name, "reference.db")
        with cm.Index(cls.reference) as index:
            index.add(cls.files, jobs=1, label="corpus", corners_file=cls.corners)
        os.environ["PYTHONPATH"] = PACKAGE_DIR + os.pathsep + os.environ.get("PYTHONPATH", "")
        with dask.config.set(cd.WORKER_CONFIG):
            cls.cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                   dashboard_address=None, silence_logs=40)
        cls.client = distributed.Client(cls.cluster, set_as_default=False)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.cluster.close()
        cls.tmp.cleanup()

    def db(self, name):
        return os.path.join(self.tmp.name, name)

    def test_distributed_index_equals_the_local_one_row_for_row(self):
        for ship_bytes in (False, True):
            db = self.db(f"dask_{ship_bytes}.db")
            s = cd.index_add(db, self.files, client=self.client, label="corpus", corners_file=self.corners,
                             ship_bytes=ship_bytes, in_flight=3, progress=False)
            self.assertEqual((s["added"], s["failed"], s["unchanged"]), (10, 2, 1), s)
            self.assertEqual(rows(db), rows(self.reference))
            by_path = {o["path"]: o for o in s["files"]}
            self.assertIn("bad.obj", by_path[self.db("bad.obj")]["message"])
            self.assertIn("missing.obj", by_path[self.db("missing.obj")]["message"])

    def test_a_circle_domain_corpus_indexed_on_workers_equals_the_local_one_field_by_field(self):
        folder = os.path.join(self.tmp.name, "circle_domains")
        os.makedirs(folder)
        files = []
        for k, (centers, radii) in enumerate((([(0.35, 0.1), (-0.3, -0.2)], [0.2, 0.12]),
                                              ([(0.4, 0.0), (-0.35, 0.1)], [0.15, 0.2]),
                                              ([(0.0, 0.45), (-0.4, -0.2), (0.4, -0.2)], [0.15, 0.12, 0.14]))):
            g = cm.circle_domain_mesh(centers, radii, 0.12)
            files.append(os.path.join(folder, f"domain{k}.obj"))
            cm.write_obj(files[-1], g.V, g.F)
        expected = self.local_and_distributed_rows_agree(folder, files)
        for path, row in expected.items():
            d = row["descriptor"]
            self.assertEqual(d["class"], "circle_domain")
            self.assertEqual(d["uncertainty_source"], "richardson")
            for loop in d["labelling"]:  # the hyperbolic lengths travel with the labelling
                self.assertGreater(loop["hyperbolic_length"], 0)
                self.assertGreater(loop["hyperbolic_length_uncertainty"], 0)

    def local_and_distributed_rows_agree(self, folder, files):
        """Indexes `files` locally (one thread) and on the cluster, checks the rows are equal field by field, and
        returns the local rows by path."""
        local = os.path.join(folder, "local.db")
        with cm.Index(local) as index:
            index.add(files, jobs=1)
        distributed_db = os.path.join(folder, "dask.db")
        s = cd.index_add(distributed_db, files, client=self.client, in_flight=2, progress=False)
        self.assertEqual((s["added"], s["failed"]), (len(files), 0), s)
        expected, got = rows(local), rows(distributed_db)
        self.assertEqual(sorted(got), sorted(expected))
        for path, row in expected.items():
            for key in sorted(set(row) | set(got[path])):
                self.assertEqual(got[path].get(key), row.get(key), f"{path}: {key}")
        return expected

    def test_period_matrix_entries_on_workers_equal_the_local_ones_field_by_field(self):
        """Genus 2 and 3 and a torus with a hole: the spectrum, its brackets, the genus and the reduced Omega travel
        through the one codec (docs/period-matrices.md "In the shape layer")."""
        folder = os.path.join(self.tmp.name, "period_matrices")
        os.makedirs(folder)
        files = []
        for genus in (2, 3):
            files.append(os.path.join(folder, f"pretzel{genus}.obj"))
            r = cli("generate", "pretzel", files[-1], "--genus", str(genus), "--max-edge", "0.2")
            self.assertEqual(r.returncode, 0, r.stderr)
        g = cm.torus_of_revolution(2.0, 1.0, 20, 10)
        files.append(os.path.join(folder, "holed_torus.obj"))
        cm.write_obj(files[-1], g.V, g.F[:-1])
        expected = self.local_and_distributed_rows_agree(folder, files)
        keys = {os.path.basename(p): row["descriptor"]["class_key"] for p, row in expected.items()}
        self.assertEqual(keys, {"pretzel2.obj": "genus2/0", "pretzel3.obj": "genus3/0", "holed_torus.obj": "genus1/1"})
        for path, row in expected.items():
            d = row["descriptor"]
            self.assertEqual(d["class"], "period_matrix")
            self.assertEqual(len(d["invariant_bounds"]), len(d["invariants"]))
            self.assertIsNotNone(d["sampling_uncertainty"])
            # The bordered surface also carries its reflection spectrum, with a sampling uncertainty per energy.
            bordered = path.endswith("holed_torus.obj")
            self.assertEqual("reflection_spectrum" in d, bordered, path)
            if bordered:
                self.assertEqual(len(d["reflection_spectrum_bounds"]), 8)
                self.assertEqual(len(d["reflection_sampling_uncertainty"]), 8)
                self.assertEqual(len(d["canonical_reflection_form"]["im"]), 2)

    def test_a_rerun_resumes_by_content_hash(self):
        db = self.db("resume.db")
        first = cd.index_add(db, self.files[:5], client=self.client, label="corpus", corners_file=self.corners,
                             progress=False)
        self.assertEqual(first["added"], 5)
        again = cd.index_add(db, self.files, client=self.client, label="corpus", corners_file=self.corners,
                             progress=False)
        statuses = {o["path"]: o["status"] for o in again["files"]}
        self.assertTrue(all(statuses[p] == "unchanged" for p in self.files[:5]), statuses)
        # the missing file has no hash: retried (and failed again); everything else is new
        self.assertEqual((again["added"], again["failed"], again["unchanged"]), (5, 2, 6), again)
        self.assertEqual(rows(db), rows(self.reference))


    def test_a_file_the_workers_cannot_read_becomes_an_error_row_naming_it(self):
        # The client hashes the file, then it is gone before a worker opens it (as when the workers' storage lacks
        # it): its row is an error naming it, with no content hash, so the same command computes it once it is back.
        folder = tempfile.mkdtemp(dir=self.tmp.name)
        path = os.path.join(folder, "vanishing.obj")
        g = cm.rectangle(1.0, 2.0, 8, 16)
        cm.write_obj(path, g.V, g.F)
        with open(path, "rb") as f:
            content = f.read()
        db = os.path.join(folder, "vanishing.db")
        prepare = cm.Index.prepare

        def prepare_then_remove(index, p, **options):
            task = prepare(index, p, **options)
            os.remove(p)
            return task

        cm.Index.prepare = prepare_then_remove
        try:
            s = cd.index_add(db, [path], client=self.client, progress=False)
        finally:
            cm.Index.prepare = prepare
        self.assertEqual((s["failed"], s["added"]), (1, 0), s)
        self.assertIn(path, s["files"][0]["message"])
        with cm.Index(db, readonly=True) as index:
            (row,) = list(index)
        self.assertEqual((row["status"], row["content_hash"]), ("error", None), row)
        self.assertIn(path, row["error"]["message"])
        with open(path, "wb") as f:
            f.write(content)
        again = cd.index_add(db, [path], client=self.client, progress=False)
        self.assertEqual((again["updated"], again["failed"]), (1, 0), again)

    def test_sigterm_exits_130_keeps_the_committed_rows_and_the_same_command_resumes(self):
        folder = tempfile.mkdtemp(dir=self.tmp.name)
        files = []
        for k, cells in enumerate((8, 90, 8, 8)):  # the second is slow enough to be in flight at the signal
            path = os.path.join(folder, f"m{k}.obj")
            g = cm.rectangle(1.0, 1.0 + 0.25 * k, cells, cells)
            cm.write_obj(path, g.V, g.F)
            files.append(path)
        db = os.path.join(folder, "interrupted.db")
        command = [CLI, "index", "add", db, *files, "--scheduler", self.cluster.scheduler_address, "--in-flight", "1"]
        run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and run.poll() is None and committed_rows(db) < 1:
            time.sleep(0.01)
        self.assertIsNone(run.poll(), "the batch finished before the signal")
        run.send_signal(signal.SIGTERM)
        _, err = run.communicate(timeout=60)
        self.assertEqual(run.returncode, 130, err)
        errors = [line for line in err.splitlines() if "error" in line]
        self.assertEqual(len(errors), 1, err)
        self.assertIn("run the same command again", errors[0])
        committed = committed_rows(db)
        self.assertGreaterEqual(committed, 1)
        self.assertLess(committed, len(files))
        again = subprocess.run(command + ["--json"], capture_output=True, text=True, timeout=120)
        self.assertEqual(again.returncode, 0, again.stderr)
        s = json.loads(again.stdout)
        self.assertEqual((s["unchanged"], s["added"]), (committed, len(files) - committed), s)


class UnreachableScheduler(unittest.TestCase):
    def test_one_error_line_exit_6_and_the_index_untouched(self):
        with tempfile.TemporaryDirectory() as folder:
            files, _ = write_corpus(folder, rectangles=1)
            address = f"tcp://127.0.0.1:{free_port()}"
            db = os.path.join(folder, "existing.db")
            self.assertEqual(cli("index", "add", db, files[0]).returncode, 0)
            before = {name: open(os.path.join(folder, name), "rb").read() for name in os.listdir(folder)}
            r = cli("index", "add", db, *files, "--scheduler", address, "--connect-timeout", "1")
            self.assertEqual(r.returncode, 6, r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn(address, r.stderr)
            after = {name: open(os.path.join(folder, name), "rb").read() for name in os.listdir(folder)}
            self.assertEqual(after, before)  # no byte of the index (or its WAL) changed, no file appeared
            self.assertEqual(cli("index", "add", db, files[0], "--scheduler", address, "--jobs", "2").returncode, 2)


class RealClusterWorkerKilled(unittest.TestCase):
    def test_sigkill_of_a_worker_then_of_the_client_loses_and_duplicates_nothing(self):
        with tempfile.TemporaryDirectory() as folder:
            files, corners = write_corpus(folder, rectangles=16, n=28)
            port = free_port()
            address = f"tcp://127.0.0.1:{port}"
            env = dict(os.environ, PYTHONPATH=PACKAGE_DIR + os.pathsep + os.environ.get("PYTHONPATH", ""),
                       **cd.worker_environment())
            procs = []
            try:
                procs.append(subprocess.Popen(
                    ["dask", "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                    env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
                for k in range(2):
                    procs.append(subprocess.Popen(
                        ["dask", "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                         "--name", f"w{k}", "--local-directory", folder],
                        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
                client = distributed.Client(address, timeout=30, set_as_default=False)
                client.wait_for_workers(2, timeout=30)
                client.close()
                db = os.path.join(folder, "dask.db")
                run = subprocess.Popen([CLI, "index", "add", db, *files, "--scheduler", address, "--label", "c",
                                        "--corners-file", corners, "--in-flight", "4"],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                def wait_for_rows(n):
                    deadline = time.monotonic() + 60
                    while time.monotonic() < deadline and run.poll() is None:
                        time.sleep(0.02)
                        try:
                            with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
                                if c.execute("SELECT COUNT(*) FROM entries").fetchone()[0] >= n:
                                    return
                        except sqlite3.Error:
                            pass
                    self.assertIsNone(run.poll(), "the batch finished before the kill: make the corpus larger")

                # Kill worker w0 once a few rows are committed: it is busy (the queue is kept 4 deep) ...
                wait_for_rows(4)
                procs[1].send_signal(signal.SIGKILL)
                procs[1].wait(timeout=10)
                # ... then the client itself: the rows it committed stay, the same command resumes.
                wait_for_rows(8)
                run.send_signal(signal.SIGKILL)
                run.wait(timeout=10)
                with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
                    committed = c.execute("SELECT COUNT(*) FROM entries").fetchone()[0]
                self.assertLess(committed, len(files) - 1)
                run = subprocess.Popen([CLI, "index", "add", db, *files, "--scheduler", address, "--label", "c",
                                        "--corners-file", corners, "--json"],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                out, err = run.communicate(timeout=120)
                self.assertEqual(run.returncode, 0, err)
                resumed = json.loads(out)
                self.assertIn("files/s", err)  # progress on stderr
                self.assertGreaterEqual(resumed["unchanged"], committed - 1)  # the error row of missing.obj: retried
                reference = os.path.join(folder, "reference.db")
                r = cli("index", "add", reference, *files, "--jobs", "1", "--label", "c", "--corners-file", corners)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(rows(db, significant=12), rows(reference, significant=12))
                self.assertEqual(len(rows(db)), len(files) - 1)  # the duplicate copy shares rect0's row
            finally:
                for p in reversed(procs):
                    if p.poll() is None:
                        p.send_signal(signal.SIGTERM)
                for p in procs:
                    try:
                        p.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        p.kill()


if __name__ == "__main__":
    unittest.main()
