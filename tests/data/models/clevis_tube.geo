// A tube (r 3 to 6, along x from 0 to 20) ending in a U-clevis: a base plate (x 20 to 24,
// |y|, |z| <= 8) and two uprights (x 24 to 36, 5 <= |y| <= 8, |z| <= 6), each with a pin hole
// r 2.5 along y at x 31.
SetFactory("OpenCASCADE");
Cylinder(1) = {0, 0, 0, 20.5, 0, 0, 6, 2*Pi};
Cylinder(2) = {-1, 0, 0, 22, 0, 0, 3, 2*Pi};
Box(3) = {20, -8, -8, 4, 16, 16};
Box(4) = {23.5, -8, -6, 12.5, 3, 12};
Box(5) = {23.5, 5, -6, 12.5, 3, 12};
Cylinder(6) = {31, -9, 0, 0, 18, 0, 2.5, 2*Pi};
BooleanUnion(10) = { Volume{1}; Delete; }{ Volume{3, 4, 5}; Delete; };
BooleanDifference(11) = { Volume{10}; Delete; }{ Volume{2, 6}; Delete; };
