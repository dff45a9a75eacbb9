// CAD defects on purpose: an L-shaped plate whose outline steps by 1e-4 at its inner corner.
// Vertices 4 and 5 (and their copies on the top face) are 1e-4 apart, the curve between them is
// 1e-4 long and the extruded step is a 1e-4 x 8 face: all tiny beside the part (43 across).
SetFactory("OpenCASCADE");
Point(1) = {0, 0, 0};
Point(2) = {30, 0, 0};
Point(3) = {30, 10, 0};
Point(4) = {10.0001, 10, 0};
Point(5) = {10, 10, 0};
Point(6) = {10, 30, 0};
Point(7) = {0, 30, 0};
For i In {1:6}
  Line(i) = {i, i+1};
EndFor
Line(7) = {7, 1};
Curve Loop(1) = {1:7};
Plane Surface(1) = {1};
Extrude {0, 0, 8} { Surface{1}; }
