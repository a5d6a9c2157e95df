"""The Python module against hostile arguments (docs/security.md): paths with NUL bytes, face ids that are not
integer ids, complex positions, special files where a mesh or an output should be. Every call here returns or
raises at once; none may read a FIFO or /dev/zero."""
import os
import re
import socket
import tempfile
import unittest

import numpy as np

import conformod as cm


class HostileArguments(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.g = cm.rectangle(2.0, 1.0, 4, 2)
        cls.mesh = os.path.join(cls.tmp.name, "r.obj")
        cm.write_obj(cls.mesh, cls.g.V, cls.g.F)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_nul_bytes_in_paths_raise_value_error_and_touch_nothing(self):
        before = sorted(os.listdir(self.tmp.name))
        for call in (lambda p: cm.write_obj(p, self.g.V, self.g.F), cm.read_mesh, cm.content_hash,
                     cm.index_entry, cm.Index, cm.module_file):
            for p in (self.path("x.obj\0evil"), os.fsencode(self.path("x.obj\0evil"))):
                with self.assertRaisesRegex(ValueError, "NUL"):
                    call(p)
        self.assertEqual(sorted(os.listdir(self.tmp.name)), before)  # neither x.obj nor an index "x.obj"

    def test_face_ids_must_be_integral_finite_and_in_range(self):
        V, F = self.g.V, self.g.F
        self.assertAlmostEqual(cm.module(V, F.astype(np.float64), corners="auto").module,
                               cm.module(V, F, corners="auto").module, places=12)  # 2.0 is the id 2
        for bad, shown in ((1.9, "1.9"), (np.nan, "nan"), (np.inf, "inf"), (1e20, "1e+20"), (-1.0, "-1.0")):
            G = F.astype(np.float64)
            G[1, 2] = bad
            with self.assertRaisesRegex(cm.InvalidInputError, "^face 1 references vertex " + re.escape(shown) + ", which") as c:
                cm.module(V, G)
            self.assertLessEqual(len(str(c.exception)), 200)
        G = F.astype(np.uint64)
        G[3, 0] = 2**64 - 1
        with self.assertRaisesRegex(cm.InvalidInputError, "^face 3 references vertex 18446744073709551615, "):
            cm.module(V, G)
        with self.assertRaisesRegex(cm.InvalidInputError, "dtype"):
            cm.module(V, F.astype(str))

    def test_complex_vertices_raise_type_error(self):
        with self.assertRaisesRegex(TypeError, "complex"):
            cm.module(self.g.V.astype(np.complex128), self.g.F)
        with self.assertRaisesRegex(TypeError, "complex"):
            cm.topology(self.g.V + 1j, self.g.F)

    def special_files(self):
        """A FIFO, a socket and a symbolic link to /dev/zero, in the scratch folder."""
        fifo, sock, zero = self.path("f.obj"), self.path("s.obj"), self.path("z.obj")
        for p in (fifo, sock, zero):
            if os.path.lexists(p):
                os.remove(p)
        os.mkfifo(fifo)
        s = socket.socket(socket.AF_UNIX)
        s.bind(sock)
        self.addCleanup(s.close)
        os.symlink("/dev/zero", zero)
        return fifo, sock, zero

    def test_special_files_are_refused_as_inputs_without_reading_them(self):
        for p in self.special_files():
            for call in (cm.content_hash, cm.read_mesh, cm.describe, cm.module_file):
                with self.assertRaisesRegex(cm.InvalidInputError, "not a regular file"):
                    call(p)
            entry = cm.index_entry(p)  # records the error in the entry, as `index add` does
            self.assertEqual(entry["status"], "error")
            self.assertRegex(entry["error"]["message"], "not a regular file$")

    def test_special_files_are_never_replaced_by_outputs(self):
        for p in self.special_files():
            kind = os.stat(p).st_mode
            with self.assertRaisesRegex(cm.InvalidInputError, "is not a regular file"):
                cm.write_obj(p, self.g.V, self.g.F)
            self.assertEqual(os.stat(p).st_mode, kind)
        # A symbolic link to a regular file: the file it names is written, the link stays.
        target, link = self.path("target.obj"), self.path("link.obj")
        cm.write_obj(target, self.g.V, self.g.F)
        if not os.path.lexists(link):
            os.symlink(target, link)
        cm.write_obj(link, 2 * self.g.V, self.g.F)
        self.assertTrue(os.path.islink(link))
        self.assertAlmostEqual(float(cm.read_mesh(target)[0].max()), 2 * float(self.g.V.max()))


if __name__ == "__main__":
    unittest.main()
