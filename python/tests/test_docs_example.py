"""The worked example of docs/python.md, run as it is written."""
import os
import re
import subprocess
import sys
import unittest

from support import SOURCE_DIR, SHARED_DIR, TempDirTest


def example_code():
    with open(os.path.join(SOURCE_DIR, "docs", "python.md")) as f:
        text = f.read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "docs/python.md has one python example"
    return blocks[0]


class DocsExample(TempDirTest):
    def test_the_worked_example_runs(self):
        with open("example.py", "w") as f:
            f.write(example_code())
        env = dict(os.environ, DUALBLOCK_SHARED_DIR=SHARED_DIR)
        out = subprocess.run([sys.executable, "example.py"], capture_output=True, text=True, env=env, timeout=600)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("singular lines: 4", out.stdout)
        self.assertIn("valid: True zones: 16", out.stdout)
        m = re.search(r"(\d+) hexes in 5 blocks, (\d+) nodes, scaled Jacobian min ([\d.]+) .* inverted 0", out.stdout)
        self.assertIsNotNone(m, out.stdout)
        self.assertGreaterEqual(float(m.group(3)), 0.3)
        # The Exodus file, read by VTK: the 5 blocks' hexes, a side set per surface, a node set per curve.
        from test_exodus_vtk import read_exodus, vtkExodusIIReader
        reader, grids = read_exodus("cylinder.exo")
        self.assertEqual(reader.GetNumberOfObjects(vtkExodusIIReader.ELEM_BLOCK), 5)
        self.assertEqual(sum(grids["block_%d" % b].GetNumberOfCells() for b in range(5)), int(m.group(1)))
        self.assertEqual(reader.GetNumberOfObjects(vtkExodusIIReader.SIDE_SET), 3)  # the tube and two caps
        # The two circles; the seam (not a feature) holds no hex node, and an empty set is left out.
        self.assertEqual(reader.GetNumberOfObjects(vtkExodusIIReader.NODE_SET), 2)
        with open("report.html") as f:
            html = f.read()
        self.assertEqual(html.count("<svg"), 3)  # blocks, hex mesh, histogram
        try:
            import matplotlib  # noqa: F401
            self.assertTrue(os.path.exists("quality.png"))
        except ImportError:
            self.assertIn("no histogram", out.stdout)
        try:
            import meshio
            mesh = meshio.read("cylinder.vtu")
            self.assertEqual(len(mesh.cells_dict["hexahedron"]), int(m.group(1)))
        except ImportError:
            self.assertIn("no cylinder.vtu", out.stdout)


if __name__ == "__main__":
    unittest.main()
