// A curved branch: a quarter ring about the z axis through the origin, centroidal radius rc,
// rectangular section t (radial, R) x w (axial, z = T), from angle 0 (the plane y = 0, physical
// surface "root") to pi/2 (the plane x = 0, physical surface "tip"); physical volume "branch".
// Hexahedra: the section is a transfinite, recombined n_t x n_w quad grid (n_t = n through the
// radial thickness, n_w = n through the width), rotated by Extrude with Layers{n_arc} (n_arc
// = 12 n) and Recombine. Parameters: gmsh -setnumber n 2 ...
DefineConstant[ n = 2, rc = 0.3, t = 0.05, w = 0.04 ];
ri = rc - t / 2;
ro = rc + t / 2;
Point(1) = {ri, 0, 0, 1};
Point(2) = {ro, 0, 0, 1};
Point(3) = {ro, 0, w, 1};
Point(4) = {ri, 0, w, 1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = n + 1;
Transfinite Curve{2, 4} = Round(n * w / t) + 1;
Transfinite Surface{1};
Recombine Surface{1};
body[] = Extrude {{0, 0, 1}, {0, 0, 0}, Pi / 2} { Surface{1}; Layers{12 * n}; Recombine; };
Physical Surface("root", 1) = {1};
Physical Surface("tip", 2) = {body[0]};
Physical Volume("branch", 3) = {body[1]};
Mesh.MshFileVersion = 4.1;
