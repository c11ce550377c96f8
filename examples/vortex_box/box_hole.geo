// A closed square tank [0, 1] x [0, 1] with a square hole [0.25, 0.75]^2 where the SPH
// runs. Every curve is divided into cells of 1/16: the coupled square's facets are
// exactly 3 SPH spacings (dx = 1/48) long, as the coupling requires.
h = 1.0 / 16;
a = 0.25; b = 0.75;
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};
Point(5) = {a, a, 0}; Point(6) = {b, a, 0}; Point(7) = {b, b, 0}; Point(8) = {a, b, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1, 2};
Transfinite Curve{1, 2, 3, 4} = 1 / h + 1;
Transfinite Curve{5, 6, 7, 8} = (b - a) / h + 1;
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
Physical Curve("coupled") = {5, 6, 7, 8};
Physical Surface("fluid") = {1};
