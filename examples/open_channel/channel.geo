// A channel [0, 1.5] x [0, 1], periodic in y, with an SPH band [0.25, 1] x [0, 1]
// between an inlet piece [0, 0.25] and an outlet piece [1, 1.5] of VoF cells 1/8 wide.
h = 1.0 / 8;
a = 0.25; b = 1.0; c = 1.5;
Point(1) = {0, 0, 0}; Point(2) = {a, 0, 0}; Point(3) = {a, 1, 0}; Point(4) = {0, 1, 0};
Point(5) = {b, 0, 0}; Point(6) = {c, 0, 0}; Point(7) = {c, 1, 0}; Point(8) = {b, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {4, 3}; Line(4) = {1, 4};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {8, 7}; Line(8) = {5, 8};
Curve Loop(1) = {1, 2, -3, -4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, -7, -8}; Plane Surface(2) = {2};
Transfinite Curve{1, 3} = a / h + 1;
Transfinite Curve{5, 7} = (c - b) / h + 1;
Transfinite Curve{2, 4, 6, 8} = 1 / h + 1;
Transfinite Surface{1}; Transfinite Surface{2}; Recombine Surface{1, 2};
Periodic Curve{3} = {1} Translate{0, 1, 0};
Periodic Curve{7} = {5} Translate{0, 1, 0};
Physical Curve("inlet") = {4};
Physical Curve("outlet") = {6};
Physical Curve("coupled") = {2, 8};
Physical Curve("bottom") = {1, 5};
Physical Curve("top") = {3, 7};
Physical Surface("fluid") = {1, 2};
