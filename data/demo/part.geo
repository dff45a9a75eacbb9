// dualblock's embedded default part: a bracket-like block with a through hole.
// Its blocking needs an O-grid around the hole; it is meshed by gmsh with OpenCASCADE.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 4, 2, 1};
Cylinder(2) = {2, 1, -0.1, 0, 0, 1.2, 0.5};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
