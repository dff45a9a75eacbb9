"""dualblock: block-structured hex meshing by dual sheets, from Python.

A Session is the state of one blocking job, as in ``dualblock run`` and ``dualblock serve``: every
method below is the journal command of the same name (docs/journal.md) with the same fields, run by
the same C++ session. A failed command raises dualblock.Error with the message the CLI prints
(``e.kind`` is "input", "usage" or "internal") and changes nothing. Warnings (a sheet direction
between two axes, gmsh's) are issued with Python's ``warnings`` module.

Meshes are numpy arrays: views of the session's own memory (read-only, valid after the session
moves on: each keeps the stage it came from alive), except ``tets()`` which is a copy.

    import dualblock
    s = dualblock.Session()
    s.load("part.step", tets=30000)
    s.frame()
    s.boundary_sheet(at=[2.5, 1.0, 0.5])
    ...
    s.hex(size=0.1)
    s.export("part.exo")
    s.report()["hex"]["min_scaled_jacobian"]

Relative paths are resolved against the current working directory at each call.
"""

import json as _json
import math as _math
import os as _os
import warnings as _warnings

from . import _core

__version__ = _core.__version__
Error = _core.Error

__all__ = ["Session", "Error", "__version__"]


def _usage_error(message):
    """An Error raised here, before the session sees the command, with the kind the C++ ones carry."""
    e = Error(message)
    e.kind = "usage"
    return e


def _point(value, name, cmd):
    try:
        point = [float(x) for x in value]
    except (TypeError, ValueError):
        raise _usage_error(f"'{cmd}': '{name}' must be three numbers, got {value!r}") from None
    if len(point) != 3:
        raise _usage_error(f"'{cmd}': '{name}' must be three numbers, got {len(point)}")
    if not all(_math.isfinite(x) for x in point):
        raise _usage_error(f"'{cmd}': '{name}' must be three finite numbers, got {point}")
    return point


def _fields(cmd, **fields):
    """The journal command `cmd` with the fields that are not None."""
    command = {"cmd": cmd}
    command.update({k: v for k, v in fields.items() if v is not None})
    return command


class Session:
    """One blocking job: load, frame, sheets, check, blocks, hex, export, with undo and redo."""

    def __init__(self):
        self._core = _core.Session()

    # -- running commands ------------------------------------------------------------------------
    def execute(self, command):
        """Runs one journal command given as a dict, e.g. {"cmd": "check"}."""
        try:
            text = _json.dumps(command, allow_nan=False)
        except (TypeError, ValueError) as e:
            name = command.get("cmd", "?") if isinstance(command, dict) else "?"
            raise _usage_error(f"'{name}': the command is not JSON (numbers must be finite): {e}") from None
        try:
            self._core.execute(text, _os.getcwd())
        finally:
            self._warn()

    def run(self, journal):
        """Runs every command of a journal file (paths in it relative to its folder)."""
        try:
            self._core.run_journal(_os.fspath(journal))
        finally:
            self._warn()

    def _warn(self):
        for message in self._core.take_warnings():
            _warnings.warn(message, stacklevel=3)

    def load(self, path, tets=None, size=None, feature_angle=None, smooth_angle=None, trust_geo=None, optimise=None,
             heal=None, angles=None, thin_walls=None):
        """Loads a model (.step .stp .igs .iges .brep .geo .msh .vtk .mesh); CAD is tet-meshed."""
        self.execute(_fields("load", path=_os.fspath(path), tets=tets, size=size, feature_angle=feature_angle,
                             smooth_angle=smooth_angle, trust_geo=trust_geo, optimise=optimise, heal=heal, angles=angles,
                             thin_walls=thin_walls))

    def frame(self, source=None, iterations=None, tolerance=None, tau=None, weights=None):
        """Computes the frame field and its singularity graph."""
        self.execute(_fields("frame", source=source, iterations=iterations, tolerance=tolerance, tau=tau,
                             weights=weights))

    def _new_sheet(self, command):
        before = set(self._core.sheet_ids())
        self.execute(command)
        new = [i for i in self._core.sheet_ids() if i not in before]
        return new[0] if new else None

    def sheet(self, at, dir):
        """Traces a dual sheet from the tet holding `at`, normal to the frame axis nearest `dir`.
        Returns the new sheet's id."""
        return self._new_sheet(_fields("sheet", at=_point(at, "at", "sheet"), dir=_point(dir, "dir", "sheet")))

    def boundary_sheet(self, at, surfaces=None, offset=None, follow_smooth=None):
        """A sheet along the surface nearest `at`, at a small offset. Returns its id."""
        return self._new_sheet(_fields("boundary_sheet", at=_point(at, "at", "boundary_sheet"),
                                       surfaces=None if surfaces is None else [int(s) for s in surfaces],
                                       offset=offset, follow_smooth=follow_smooth))

    def plane_sheet(self, at, normal):
        """The plane through `at` with `normal`, as a sheet that ignores the field. Returns its id."""
        return self._new_sheet(_fields("plane_sheet", at=_point(at, "at", "plane_sheet"), normal=_point(normal, "normal", "plane_sheet")))

    def remove_sheet(self, id):
        """Removes the sheet `id`."""
        self.execute(_fields("remove_sheet", id=int(id)))

    def check(self, relax_3_5=None):
        """Builds the dual zones and checks the validity rules (report()["validity"])."""
        self.execute(_fields("check", relax_3_5=relax_3_5))

    def blocks(self):
        """Extracts the hexahedral blocks."""
        self.execute({"cmd": "blocks"})

    def hex(self, size=None, cells=None, smooth=None, optimise=None):
        """Meshes the blocks with hexahedra."""
        self.execute(_fields("hex", size=size, cells=cells, smooth=smooth, optimise=optimise))

    def export(self, path):
        """Writes the hex mesh (.vtu .msh .mesh .cgns .exo) or zones/blocks/sheets .vtk."""
        self.execute(_fields("export", path=_os.fspath(path)))

    def undo(self):
        self.execute({"cmd": "undo"})

    def redo(self):
        self.execute({"cmd": "redo"})

    @property
    def can_undo(self):
        return self._core.can_undo()

    @property
    def can_redo(self):
        return self._core.can_redo()

    # -- results ---------------------------------------------------------------------------------
    def journal(self):
        """The accepted commands as dicts, in order: replayed, they give this state."""
        return _json.loads(self._core.journal_json())

    def report(self):
        """The report as a dict, with the keys of `dualblock run --json` (docs/journal.md)."""
        return _json.loads(self._core.report_json())

    def report_html(self, title="dualblock report"):
        """report.html as a string: the self-contained page `dualblock run --out` writes."""
        return self._core.report_html(title)

    def sheet_ids(self):
        return list(self._core.sheet_ids())

    def tet_vertices(self):
        """#V by 3 float64 (view)."""
        return self._core.tet_vertices()

    def tets(self):
        """#T by 4 uint32 vertex indices, positively oriented (a copy)."""
        return self._core.tets()

    def hex_points(self):
        """#N by 3 float64 (view)."""
        return self._core.hex_points()

    def hex_cells(self):
        """#H by 8 uint32 node indices in VTK hexahedron order (view)."""
        return self._core.hex_cells()

    def hex_blocks(self):
        """#H uint32: each hex's block (view)."""
        return self._core.hex_blocks()

    def scaled_jacobian(self):
        """#H float64: Verdict's scaled Jacobian per hex, 1e30 for a degenerate one (view)."""
        return self._core.scaled_jacobian()

    def sheet_surface(self, id):
        """(points #P by 3 float64, triangles #T by 3 uint32): the display surface of sheet `id` (views)."""
        return self._core.sheet_surface(int(id))
