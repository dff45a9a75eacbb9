#pragma once
// Runs the independent checkers the tests compare against (VTK, gmsh, cgnscheck), all Debian
// packages that scripts/setup installs; a missing one makes the test fail, not skip.
#include <sys/wait.h>

#include <cstdio>
#include <map>
#include <sstream>
#include <string>

namespace dualblock::testing {

struct Command {
  int status = -1;
  std::string output;  // stdout and stderr
};

inline Command run_command(const std::string& command) {
  Command r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) r.output.append(buffer, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// key=value lines of a checker's output.
inline std::map<std::string, std::string> parse_keys(const std::string& output) {
  std::map<std::string, std::string> keys;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) keys[line.substr(0, eq)] = line.substr(eq + 1);
  return keys;
}

// VTK's own reader and vtkMeshQuality on a .vtu: prints points, cells, hexahedra, min_quality, and
// when the file has them: min_sj and max_diff (largest |quality - scaled_jacobian|), the `block`
// cell array and the `dim` point array.
// Run with Debian's interpreter (/usr/bin/python3): the one on PATH may lack python3-vtk9.
inline constexpr const char* kVtkQualityCheck = R"(import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
q = vtkMeshQuality()
q.SetInputData(g)
q.SetHexQualityMeasureToScaledJacobian()
q.Update()
quality = q.GetOutput().GetCellData().GetArray("Quality")
cd = g.GetCellData()
sj = cd.GetArray("scaled_jacobian")
block = cd.GetArray("block")
dim = g.GetPointData().GetArray("dim")
n = g.GetNumberOfCells()
print("points=%d" % g.GetNumberOfPoints())
print("cells=%d" % n)
print("hexahedra=%d" % sum(1 for c in range(n) if g.GetCellType(c) == 12))
print("min_quality=%.17g" % min((quality.GetValue(c) for c in range(n)), default=float("nan")))
if sj is not None:
    print("min_sj=%.17g" % min(sj.GetValue(c) for c in range(n)))
    print("max_diff=%.17g" % max(abs(quality.GetValue(c) - sj.GetValue(c)) for c in range(n)))
print("blocks=%s" % ",".join(str(int(block.GetValue(c))) for c in range(n)))
if dim is not None:
    print("dims=%s" % ",".join(str(int(dim.GetValue(p))) for p in range(g.GetNumberOfPoints())))
)";

// VTK's Verdict on a .vtu, summed: hexahedra, inverted (scaled Jacobian <= 0), min_sj and volume (the
// sum of Verdict's hex volumes). Short output for meshes of any size.
inline constexpr const char* kVtkVerdictSummary = R"(import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
def measure(setter):
    q = vtkMeshQuality()
    q.SetInputData(g)
    setter(q)
    q.Update()
    a = q.GetOutput().GetCellData().GetArray("Quality")
    return [a.GetValue(c) for c in range(g.GetNumberOfCells())]
sj = measure(lambda q: q.SetHexQualityMeasureToScaledJacobian())
vol = measure(lambda q: q.SetHexQualityMeasureToVolume())
print("hexahedra=%d" % sum(1 for c in range(g.GetNumberOfCells()) if g.GetCellType(c) == 12))
print("inverted=%d" % sum(1 for x in sj if x <= 0))
print("min_sj=%.17g" % min(sj, default=float("nan")))
print("volume=%.17g" % sum(vol))
)";

}  // namespace dualblock::testing
