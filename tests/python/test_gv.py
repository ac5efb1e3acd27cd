"""The Python module gv (python/gv.cpp) in the build tree.

    PYTHONPATH=build/python python3 tests/python/test_gv.py tests/vectors

Decodes every conformance vector to NumPy and checks the MD5 of each frame's samples, computed
here with hashlib, against the vector's digests; checks positions against the header's
dequantization; encodes a torus animation made with NumPy, decodes and evaluates it; and checks
that bad input raises gv.Error naming what is wrong.
"""
import glob
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import gv

VECTORS = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "vectors")


def digests(path):
    """(display, md5) pairs of a vector's .md5 file, decode order."""
    with open(path) as f:
        return [(int(d), m) for d, m in (line.split() for line in f if line.strip())]


def md5(samples):
    return hashlib.md5(np.ascontiguousarray(samples).astype("<i2").tobytes()).hexdigest()


def torus(frames=4, ring=16, tube=8):
    """A closed genus-1 mesh breathing over `frames` frames: faces (T, 3), positions (F, V, 3)."""
    u, v = np.meshgrid(np.arange(ring) * 2 * np.pi / ring, np.arange(tube) * 2 * np.pi / tube, indexing="ij")
    faces = []
    for i in range(ring):
        for j in range(tube):
            a, b = i * tube + j, ((i + 1) % ring) * tube + j
            c, d = ((i + 1) % ring) * tube + (j + 1) % tube, i * tube + (j + 1) % tube
            faces += [(a, b, c), (a, c, d)]
    pos = []
    for f in range(frames):
        r = 0.3 + 0.05 * np.sin(f)
        x = (1 + r * np.cos(v)) * np.cos(u)
        y = (1 + r * np.cos(v)) * np.sin(u)
        z = r * np.sin(v) * (1 + 0.1 * f)
        pos.append(np.stack([x, y, z], axis=-1).reshape(-1, 3))
    return np.array(faces, dtype=np.int64), np.array(pos)


class Decode(unittest.TestCase):
    def test_every_vector_matches_its_digests(self):
        files = sorted(glob.glob(os.path.join(VECTORS, "*.md5")))
        self.assertGreater(len(files), 5)
        for d in files:
            m = re.match(r"(.*?)(?:\.lod(\d+))?\.md5$", os.path.basename(d))
            stream, lod = os.path.join(VECTORS, m.group(1) + ".gv"), int(m.group(2) or 0)
            with self.subTest(vector=os.path.basename(d)):
                got = [(f.display, md5(f.samples)) for f in gv.Reader(stream, lod=lod)]
                self.assertEqual(got, digests(d))

    def test_decode_is_display_order_with_positions(self):
        stream = os.path.join(VECTORS, "gop_ball65_global_dd137.gv")
        d = gv.decode(stream)
        want = dict(digests(os.path.join(VECTORS, "gop_ball65_global_dd137.md5")))
        self.assertEqual(list(d["display"]), sorted(want))
        self.assertEqual(d["samples"].shape, (len(want), 3, 65, 65))
        self.assertEqual(d["samples"].dtype, np.int16)
        for k, disp in enumerate(d["display"]):
            self.assertEqual(md5(d["samples"][k]), want[disp])
        # positions = (origin + sample * step) * 2^-exponent of the header (bitstream.md 4.3),
        # recomputed here from the header's fields and the samples.
        r = gv.Reader(stream)
        first = next(r)
        self.assertEqual(first.type, "I")
        h = r.sequences[0]
        self.assertEqual((h["grid"], h["frame_count"], h["fps"]), (65, len(want), (30, 1)))
        want_pos = np.stack([(h["origin"][c] + first.samples[c].astype(np.float64).ravel() * h["step"][c]) *
                             2.0 ** -h["exponent"] for c in range(3)], axis=-1).astype(np.float32)
        self.assertEqual(first.positions.shape, (65 * 65, 3))
        self.assertTrue(np.array_equal(first.positions, want_pos))
        self.assertTrue(np.array_equal(d["positions"][list(d["display"]).index(first.display)], want_pos))

    def test_damage_is_reported_and_decode_refuses_it(self):
        with open(os.path.join(VECTORS, "gop_ball65_global_dd137.gv"), "rb") as f:
            data = bytearray(f.read())
        data[len(data) // 2] ^= 0xFF
        with tempfile.TemporaryDirectory() as t:
            bad = os.path.join(t, "bad.gv")
            with open(bad, "wb") as f:
                f.write(data)
            r = gv.Reader(bad)
            frames = list(r)
            self.assertTrue(r.damage, "a flipped byte in a frame packet must be reported")
            self.assertLess(len(frames), 12)
            with self.assertRaisesRegex(gv.Error, r"bad\.gv: byte \d+"):
                gv.decode(bad)
        with self.assertRaisesRegex(gv.Error, "nope.gv: cannot open"):
            gv.Reader("nope.gv")


class Encode(unittest.TestCase):
    def test_encode_decode_evaluate(self):
        faces, pos = torus()
        data = gv.encode(faces, pos, size=17, bpv=16, gop=4)
        self.assertIsInstance(data, bytes)
        self.assertEqual(data[:2], b"GV")
        with tempfile.TemporaryDirectory() as t:
            path = os.path.join(t, "torus.gv")
            with open(path, "wb") as f:
                f.write(data)
            d = gv.decode(path)
        self.assertEqual(list(d["display"]), [0, 1, 2, 3])
        e = gv.evaluate(faces, pos, data, samples=2000)
        self.assertEqual(e["l2_e4"].shape, (4,))
        self.assertAlmostEqual(e["bpvf"], 8 * len(data) / (pos.shape[1] * pos.shape[0]))
        self.assertLess(e["mean_l2_e4"], 200)  # 17x17 images of a 128-vertex torus: coarse but close
        self.assertGreater(e["mean_l2_e4"], 0)
        # A second encode at a higher rate is no worse.
        better = gv.evaluate(faces, pos, gv.encode(faces, pos, size=17, bpv=64, gop=4), samples=2000)
        self.assertLessEqual(better["mean_l2_e4"], e["mean_l2_e4"] * 1.05)

    @staticmethod
    def write_obj_frames(folder, faces, pos):
        for f in range(pos.shape[0]):
            with open(os.path.join(folder, "%02d.obj" % f), "w") as o:
                o.writelines("v %r %r %r\n" % tuple(float(x) for x in p) for p in pos[f])
                o.writelines("f %d %d %d\n" % tuple(int(i) + 1 for i in tri) for tri in faces)

    @unittest.skipUnless(os.environ.get("GV_BIN"), "GV_BIN (the gv command) not set")
    def test_defaults_are_gv_encodes(self):
        # The same animation through gv encode with no options and gv.encode with none: the same bytes.
        faces, pos = torus()
        with tempfile.TemporaryDirectory() as t:
            self.write_obj_frames(t, faces, pos)
            out = os.path.join(t, "cli.gv")
            subprocess.run([os.environ["GV_BIN"], "encode", t, "-o", out, "-q"], check=True)
            with open(out, "rb") as f:
                cli = f.read()
        self.assertEqual(gv.encode(faces, pos), cli)

    @unittest.skipUnless(os.environ.get("GV_BIN"), "GV_BIN (the gv command) not set")
    def test_evaluate_is_gv_eval(self):
        # gv.evaluate and gv eval give the same figures, on the grid and on the original mesh.
        faces, pos = torus()
        with tempfile.TemporaryDirectory() as t:
            frames = os.path.join(t, "frames")
            os.mkdir(frames)
            self.write_obj_frames(frames, faces, pos)
            for extra, original in ((["--size", "17"], False), (["--connectivity", "original", "--size", "33"], True)):
                out = os.path.join(t, "s.gv")
                subprocess.run([os.environ["GV_BIN"], "encode", frames, "-o", out, "-q", "-y", "--bpv", "24"] + extra,
                               check=True)
                cli = json.loads(subprocess.run([os.environ["GV_BIN"], "eval", frames, out, "--samples", "3000", "--json"],
                                                check=True, capture_output=True, text=True).stdout)
                with open(out, "rb") as f:
                    e = gv.evaluate(faces, pos, f.read(), samples=3000)
                self.assertEqual(e["original_connectivity"], original)
                self.assertEqual(cli["connectivity"], "original" if original else "grid")
                self.assertAlmostEqual(e["mean_l2_e4"], cli["mean_l2_e4"], places=9)
                self.assertAlmostEqual(e["mean_hausdorff_e4"], cli["mean_hausdorff_e4"], places=9)
                self.assertAlmostEqual(e["bpvf"], cli["bpvf"], places=9)

    def test_bad_input_raises_gv_error(self):
        faces, pos = torus()
        with self.assertRaisesRegex(gv.Error, "faces: face 0 names vertex 999"):
            gv.encode(np.array([[0, 1, 999]]), pos)
        with self.assertRaisesRegex(gv.Error, r"positions: want an array of shape \(F, V, 3\)"):
            gv.encode(faces, pos[:, :, :2])
        with self.assertRaisesRegex(gv.Error, "filter 'haar'"):
            gv.encode(faces, pos, size=17, filter="haar")
        with self.assertRaisesRegex(gv.Error, "size 18"):
            gv.encode(faces, pos, size=18)


if __name__ == "__main__":
    print("gv", gv.__version__, "bitstream", gv.bitstream_version, file=sys.stderr)
    unittest.main()
