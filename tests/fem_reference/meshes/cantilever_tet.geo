// The fem_test::cantilever() beam as an unstructured tetrahedral gmsh mesh: 0.5 x 0.05 x 0.05 m
// from the origin, linear tetrahedra (Mesh.ElementOrder 1) of target edge length 0.05 / n
// (gmsh's Delaunay mesher; n edges through the depth). The geometry is built by extrusion as in
// cantilever.geo, without Layers, so that gmsh meshes it freely. Physical groups: surfaces "root"
// (the end at the origin) and "tip" (the other end), volume "beam". Parameter: gmsh -setnumber n 4
DefineConstant[ n = 4 ];
h = 0.05 / n;
Point(1) = {0, 0, 0, h};
line[] = Extrude {0.5, 0, 0} { Point{1}; };
face[] = Extrude {0, 0.05, 0} { Curve{line[1]}; };
body[] = Extrude {0, 0, 0.05} { Surface{face[1]}; };
// Lateral surfaces of the last extrusion follow the boundary curves of face[1]: the line, its
// end edge (face[3], the tip), the top edge, its start edge (face[2], the root).
Physical Surface("root", 1) = {body[5]};
Physical Surface("tip", 2) = {body[3]};
Physical Volume("beam", 3) = {body[1]};
Mesh.CharacteristicLengthMax = h;
Mesh.ElementOrder = 1;
Mesh.MshFileVersion = 4.1;
