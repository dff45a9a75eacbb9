// A round bar with a 31-degree and a 29-degree join: a cylinder (r 5, z 0..6) between a cone
// widening up to it (z -4..0, its side 31 degrees off the cylinder's) and a cone narrowing above it
// (z 6..9, 29 degrees off). Curved on both sides of each join, so faceting moves a mesh-measured
// angle with the mesh size; the CAD's normals give 31 and 29 exactly.
SetFactory("OpenCASCADE");
Cylinder(1) = {0, 0, 0, 0, 0, 6, 5};
Cone(2) = {0, 0, -4, 0, 0, 4, 5 - 4 * Tan(31 * Pi / 180), 5};
Cone(3) = {0, 0, 6, 0, 0, 3, 5, 5 - 3 * Tan(29 * Pi / 180)};
BooleanUnion{ Volume{1}; Delete; }{ Volume{2, 3}; Delete; }
