"""export part.exo checked independently: VTK's Exodus II reader (python3-vtk9) reads the file the
session wrote and finds the session's hexes, nodes, side sets and node sets."""
import unittest

import numpy as np

import dualblock
from support import TempDirTest, blocked_cube

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOExodus import vtkExodusIIReader


def read_exodus(path):
    r = vtkExodusIIReader()
    r.SetFileName(path)
    r.UpdateInformation()
    for kind in (vtkExodusIIReader.ELEM_BLOCK, vtkExodusIIReader.SIDE_SET, vtkExodusIIReader.NODE_SET):
        for i in range(r.GetNumberOfObjects(kind)):
            r.SetObjectStatus(kind, i, 1)
    r.SetElementResultArrayStatus("scaled_jacobian", 1)
    r.GenerateGlobalNodeIdArrayOn()
    r.GenerateGlobalElementIdArrayOn()
    r.Update()
    out = {}
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        out[it.GetCurrentMetaData().Get(r.GetOutput().NAME())] = it.GetCurrentDataObject()
        it.GoToNextItem()
    return r, out


class ExodusThroughVtk(TempDirTest):
    def test_vtk_reads_the_same_mesh(self):
        s = blocked_cube(dualblock, cells=3)
        s.export("part.exo")
        report = s.report()
        r, grids = read_exodus("part.exo")
        self.assertEqual(r.GetNumberOfObjects(vtkExodusIIReader.ELEM_BLOCK), report["blocks"]["count"])
        self.assertEqual(r.GetNumberOfObjects(vtkExodusIIReader.SIDE_SET), 6)  # the cube's surfaces
        self.assertEqual(r.GetNumberOfObjects(vtkExodusIIReader.NODE_SET), 12)  # and its curves
        points, cells, sj = s.hex_points(), s.hex_cells(), s.scaled_jacobian()
        hexes = 0
        for b in range(report["blocks"]["count"]):
            g = grids["block_%d" % b]
            n = g.GetNumberOfCells()
            hexes += n
            self.assertTrue(all(g.GetCellType(c) == 12 for c in range(n)))  # VTK_HEXAHEDRON
            node_ids = vtk_to_numpy(g.GetPointData().GetArray("GlobalNodeId")) - 1
            # VTK's reader keeps coordinates in single precision (the file has doubles: test_io reads them back).
            xyz = vtk_to_numpy(g.GetPoints().GetData())
            np.testing.assert_array_equal(xyz, points[node_ids].astype(xyz.dtype))
            elements = vtk_to_numpy(g.GetCellData().GetArray("GlobalElementId")) - 1
            for c in range(n):
                ids = g.GetCell(c).GetPointIds()
                self.assertEqual([int(node_ids[ids.GetId(k)]) for k in range(8)], cells[elements[c]].tolist())
            np.testing.assert_array_equal(vtk_to_numpy(g.GetCellData().GetArray("scaled_jacobian")), sj[elements])
        self.assertEqual(hexes, report["hex"]["cells"])
        faces = sum(g.GetNumberOfCells() for name, g in grids.items() if name.startswith("surface_"))
        self.assertEqual(faces, report["hex"]["boundary_quads"])
        # Each curve of the cube holds 4 nodes (3 cells along it, both corner vertices).
        curves = [g.GetNumberOfPoints() for name, g in grids.items() if name.startswith("curve_")]
        self.assertEqual(curves, [4] * 12)

    def test_bad_paths_are_clear_errors_and_leave_nothing(self):
        import os
        s = blocked_cube(dualblock, cells=1)
        with self.assertRaises(dualblock.Error) as e:
            s.export("missing/part.exo")
        self.assertIn("the folder", str(e.exception))
        self.assertIn("does not exist", str(e.exception))
        os.mkdir("folder.exo")
        with self.assertRaises(dualblock.Error) as e:
            s.export("folder.exo")
        self.assertIn("it is a folder", str(e.exception))
        os.chmod(self.tmp, 0o500)
        try:
            if os.access(self.tmp, os.W_OK):
                return  # root writes anywhere
            with self.assertRaises(dualblock.Error) as e:
                s.export("part.exo")
            self.assertIn("cannot write", str(e.exception))
        finally:
            os.chmod(self.tmp, 0o700)
        self.assertEqual(sorted(os.listdir(self.tmp)), ["folder.exo"])


if __name__ == "__main__":
    unittest.main()
