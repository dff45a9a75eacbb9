"""The dualblock module drives the same session as the CLI: commands, errors, undo, the report and
the meshes as numpy arrays."""
import json
import os
import subprocess
import unittest
import warnings

import numpy as np

import dualblock
from support import CUBE, TempDirTest, blocked_cube


class Pipeline(TempDirTest):
    @classmethod
    def setUpClass(cls):
        cls.s = blocked_cube(dualblock)
        cls.report = cls.s.report()

    def test_report_has_the_cli_keys(self):
        # The journal of the session, run by the CLI, gives a report with the same keys and counts.
        journal = os.path.join(self.tmp, "cube.jsonl")
        with open(journal, "w") as f:
            for command in self.s.journal():
                f.write(json.dumps(command) + "\n")
        cli = os.environ.get("DUALBLOCK_CLI")
        if not cli:
            self.skipTest("DUALBLOCK_CLI is not set (ctest sets it)")
        out = subprocess.run([cli, "--quiet", "run", journal, "--json"], capture_output=True, text=True, check=True)
        expected = json.loads(out.stdout)
        self.assertEqual(sorted(self.report.keys()), sorted(expected.keys()))
        for stage in ("mesh", "validity", "blocks", "hex"):
            self.assertEqual(sorted(self.report[stage].keys()), sorted(expected[stage].keys()), stage)
        self.assertEqual(self.report["mesh"]["tets"], expected["mesh"]["tets"])
        self.assertEqual(self.report["hex"]["cells"], expected["hex"]["cells"])

    def test_counts(self):
        self.assertTrue(self.report["validity"]["valid"])
        self.assertEqual(self.report["blocks"]["count"], 1)
        self.assertEqual(self.report["hex"]["cells"], 27)
        self.assertEqual(self.report["hex"]["nodes"], 64)
        self.assertEqual(self.report["hex"]["boundary_quads"], 54)
        self.assertEqual([c["cmd"] for c in self.s.journal()],
                         ["load", "frame", "sheet", "sheet", "sheet", "check", "blocks", "hex"])
        self.assertEqual(self.s.sheet_ids(), [1, 2, 3])

    def test_tet_mesh_arrays(self):
        v, t = self.s.tet_vertices(), self.s.tets()
        self.assertEqual(v.shape, (self.report["mesh"]["vertices"], 3))
        self.assertEqual(t.shape, (self.report["mesh"]["tets"], 4))
        self.assertEqual(v.dtype, np.float64)
        self.assertEqual(t.dtype, np.uint32)
        a, b, c, d = (v[t[:, k]] for k in range(4))
        volumes = np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6
        self.assertTrue((volumes > 0).all())
        self.assertAlmostEqual(volumes.sum(), self.report["volume"], places=9)
        np.testing.assert_allclose(v.min(axis=0), self.report["bbox"][:3])

    def test_hex_arrays_are_read_only_views(self):
        p, c, q, blocks = self.s.hex_points(), self.s.hex_cells(), self.s.scaled_jacobian(), self.s.hex_blocks()
        self.assertEqual(p.shape, (64, 3))
        self.assertEqual(c.shape, (27, 8))
        self.assertEqual(q.shape, (27,))
        self.assertEqual(c.dtype, np.uint32)
        self.assertEqual(set(blocks.tolist()), {0})
        self.assertEqual(int(c.max()), 63)
        self.assertAlmostEqual(float(q.min()), self.report["hex"]["min_scaled_jacobian"], places=12)
        self.assertFalse(p.flags.writeable)
        with self.assertRaises(ValueError):
            p[0, 0] = 1
        # No copy: two calls see the same memory.
        self.assertTrue(np.shares_memory(p, self.s.hex_points()))
        self.assertFalse(p.flags.owndata)

    def test_sheet_surfaces(self):
        for i in self.s.sheet_ids():
            points, triangles = self.s.sheet_surface(i)
            self.assertEqual(points.shape[1], 3)
            self.assertEqual(triangles.shape[1], 3)
            self.assertGreater(len(triangles), 0)
            self.assertLess(int(triangles.max()), len(points))
        with self.assertRaises(dualblock.Error) as e:
            self.s.sheet_surface(9)
        self.assertIn("there is no sheet 9", str(e.exception))

    def test_report_html_has_pictures(self):
        import xml.etree.ElementTree as ET
        html = self.s.report_html("cube")
        svgs = []
        start = html.find("<svg")
        while start >= 0:
            end = html.index("</svg>", start) + len("</svg>")
            svgs.append(ET.fromstring(html[start:end]))  # well-formed XML
            start = html.find("<svg", end)
        ns = "{http://www.w3.org/2000/svg}"
        labels = [s.get("aria-label") for s in svgs]
        self.assertIn("block structure", labels)
        self.assertIn("hex mesh coloured by scaled Jacobian", labels)
        blocks = svgs[labels.index("block structure")]
        hexes = svgs[labels.index("hex mesh coloured by scaled Jacobian")]
        self.assertEqual(len(blocks.findall(f".//{ns}polygon")), self.report["blocks"]["boundary_faces"])
        self.assertEqual(len(hexes.findall(f".//{ns}polygon")), self.report["hex"]["boundary_quads"])
        legend = hexes.find(f"{ns}g[@class='legend']")
        self.assertIsNotNone(legend)
        self.assertEqual(len(legend.findall(f"{ns}rect")), 11)
        self.assertNotIn("<script", html)


class Commands(TempDirTest):
    def test_errors_carry_the_cli_messages_and_change_nothing(self):
        s = dualblock.Session()
        with self.assertRaises(dualblock.Error) as e:
            s.load("missing.step")
        self.assertIn("missing.step", str(e.exception))
        self.assertEqual(e.exception.kind, "input")
        with self.assertRaises(dualblock.Error) as e:
            s.frame()
        self.assertIn("'frame': no model is loaded (run 'load' first)", str(e.exception))
        with self.assertRaises(dualblock.Error) as e:
            s.undo()
        self.assertIn("'undo': there is nothing to undo", str(e.exception))
        with self.assertRaises(dualblock.Error) as e:
            s.execute({"cmd": "load", "path": "a.step", "tet": 5})
        self.assertIn("unknown field 'tet'", str(e.exception))
        with self.assertRaises(dualblock.Error) as e:
            s.sheet(at=[0, 0], dir=[1, 0, 0])
        self.assertEqual(str(e.exception), "'sheet': 'at' must be three numbers, got 2")
        self.assertEqual(e.exception.kind, "usage")
        with self.assertRaises(dualblock.Error) as e:
            s.sheet(at=[float("nan"), 0, 0], dir=[1, 0, 0])
        self.assertIn("'sheet': 'at' must be three finite numbers", str(e.exception))
        with self.assertRaises(dualblock.Error) as e:
            s.plane_sheet(at="abc", normal=[0, 0, 1])
        self.assertEqual(e.exception.kind, "usage")
        with self.assertRaises(dualblock.Error) as e:
            s.execute({"cmd": "check", "x": float("inf")})
        self.assertIn("'check': the command is not JSON", str(e.exception))
        with self.assertRaises(dualblock.Error) as e:
            s.tet_vertices()
        self.assertIn("no model is loaded", str(e.exception))
        self.assertEqual(s.journal(), [])
        self.assertEqual(s.report(), {})
        self.assertTrue(issubclass(dualblock.Error, RuntimeError))

    def test_undo_redo_and_arrays_outliving_their_stage(self):
        s = blocked_cube(dualblock, cells=2)
        cells = s.hex_cells()
        s.remove_sheet(2)
        self.assertEqual(s.sheet_ids(), [1, 3])
        self.assertNotIn("hex", s.report())
        with self.assertRaises(dualblock.Error) as e:
            s.hex_points()
        self.assertIn("no hex mesh (run 'hex' first)", str(e.exception))
        self.assertEqual(cells.shape, (8, 8))  # still valid: the array keeps its stage alive
        self.assertEqual(int(cells.max()), 26)
        self.assertTrue(s.can_undo)
        s.undo()
        self.assertEqual(s.sheet_ids(), [1, 2, 3])
        self.assertEqual(s.report()["hex"]["cells"], 8)
        s.redo()
        self.assertEqual(s.sheet_ids(), [1, 3])
        self.assertFalse(s.can_redo)
        self.assertEqual(s.journal()[-3:], [{"cmd": "remove_sheet", "id": 2}, {"cmd": "undo"}, {"cmd": "redo"}])

    def test_a_direction_between_two_axes_warns(self):
        s = dualblock.Session()
        s.load(CUBE, tets=3000)
        s.frame()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            i = s.sheet(at=[0.47, 0.52, 0.49], dir=[1, 0.95, 0])
        self.assertEqual(i, 1)
        self.assertTrue(any("between two frame axes" in str(w.message) for w in caught), [str(w.message) for w in caught])

    def test_plane_and_boundary_sheets(self):
        s = dualblock.Session()
        s.load(CUBE, tets=3000)
        s.frame()
        plane = s.plane_sheet(at=[0.5, 0.5, 0.5], normal=[0, 0, 1])
        ring = s.boundary_sheet(at=[0.5, 0.5, 0.0], offset=0.2, follow_smooth=False)
        self.assertEqual((plane, ring), (1, 2))
        sheets = {x["id"]: x for x in s.report()["sheets"]}
        self.assertEqual(sheets[1]["kind"], "plane")
        self.assertEqual(sheets[2]["kind"], "boundary")
        self.assertAlmostEqual(sheets[2]["offset"], 0.2)
        points, _ = s.sheet_surface(plane)
        np.testing.assert_allclose(points[:, 2], 0.5, atol=1e-6)  # the plane z = 0.5 (cuts snap to vertices)
        self.assertEqual(s.journal()[-2:], [
            {"cmd": "plane_sheet", "at": [0.5, 0.5, 0.5], "normal": [0.0, 0.0, 1.0]},
            {"cmd": "boundary_sheet", "at": [0.5, 0.5, 0.0], "offset": 0.2, "follow_smooth": False}])

    def test_run_journal_and_export_paths(self):
        with open("j.jsonl", "w") as f:
            f.write('{"cmd":"load","path":"%s","tets":3000}\n{"cmd":"frame"}\n{"cmd":"fly"}\n' % CUBE)
        s = dualblock.Session()
        with self.assertRaises(dualblock.Error) as e:
            s.run("j.jsonl")
        self.assertIn("j.jsonl:3:", str(e.exception))
        self.assertEqual([c["cmd"] for c in s.journal()], ["load", "frame"])
        with self.assertRaises(dualblock.Error) as e:
            s.export("part.exo")
        self.assertIn("no hex mesh (run 'hex' first)", str(e.exception))
        self.assertEqual(os.listdir(self.tmp), ["j.jsonl"])


if __name__ == "__main__":
    unittest.main()
