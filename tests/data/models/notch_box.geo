// A box 20 x 10 x 10 with a cylindrical notch r 4 across its top (axis along y at x 10, z 10).
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 20, 10, 10};
Cylinder(2) = {10, -1, 10, 0, 12, 0, 4, 2*Pi};
BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }
