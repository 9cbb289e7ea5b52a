// A mesh that mixes cell kinds, which fem_reference refuses: two disjoint unit-centimetre cubes,
// the first of hexahedra (structured extrusion with Recombine), the second of tetrahedra.
// Physical groups: volumes "hexes" and "tets", surface "hex_end" (the first cube's face x = 0).
a = 0.01;
Point(1) = {0, 0, 0, a};
l1[] = Extrude {a, 0, 0} { Point{1}; Layers{2}; };
f1[] = Extrude {0, a, 0} { Curve{l1[1]}; Layers{2}; Recombine; };
v1[] = Extrude {0, 0, a} { Surface{f1[1]}; Layers{2}; Recombine; };
Point(100) = {3 * a, 0, 0, a / 2};
l2[] = Extrude {a, 0, 0} { Point{100}; };
f2[] = Extrude {0, a, 0} { Curve{l2[1]}; };
v2[] = Extrude {0, 0, a} { Surface{f2[1]}; };
Physical Surface("hex_end", 1) = {v1[5]};
Physical Volume("hexes", 2) = {v1[1]};
Physical Volume("tets", 3) = {v2[1]};
Mesh.MshFileVersion = 4.1;
