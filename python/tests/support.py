"""Shared by the Python tests: paths from ctest's environment and a temporary folder."""
import os
import shutil
import tempfile
import unittest

SOURCE_DIR = os.environ.get("DUALBLOCK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DATA_DIR = os.environ.get("DUALBLOCK_TEST_DATA_DIR", os.path.join(SOURCE_DIR, "tests", "data"))
SHARED_DIR = os.environ.get("DUALBLOCK_SHARED_DIR", os.path.join(SOURCE_DIR, "..", "shared"))
CUBE = os.path.join(DATA_DIR, "models", "cube.geo")


class TempDirTest(unittest.TestCase):
    """Each test runs in a fresh temporary folder (the working directory), removed afterwards."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dualblock-pytest-")
        self.old_cwd = os.getcwd()
        os.chdir(self.tmp)

    def tearDown(self):
        os.chdir(self.old_cwd)
        shutil.rmtree(self.tmp, ignore_errors=True)


def blocked_cube(dualblock, cells=3, tets=3000):
    """The cube with one sheet per axis: 1 block of cells^3 hexes."""
    s = dualblock.Session()
    s.load(CUBE, tets=tets)
    s.frame()
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1]):
        s.sheet(at=[0.47, 0.52, 0.49], dir=axis)
    s.check()
    s.blocks()
    s.hex(cells=cells)
    return s
