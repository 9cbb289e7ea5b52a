// The fem_test::cantilever() beam as a gmsh volume mesh: 0.5 x 0.05 x 0.05 m, hexahedra by
// translational extrusion with Layers + Recombine (10 n x n x n cells, n through the depth),
// rigidly rotated by `angle` [rad] about the unit axis along (ax, ay, az) through the origin
// (angle 0: the box scene's beam from the origin). The rotation is built into the extrusion
// vectors (Rodrigues' formula, Q = I + sin(a) K + (1 - cos(a)) K^2, K the cross-product matrix of
// the unit axis) because rotating an extruded geometry afterwards breaks gmsh's structured
// extrusion. Physical groups: surfaces "root" (the end at the origin) and "tip" (the other end),
// volume "beam". Parameters: gmsh -setnumber n 4 -setnumber angle 0.7 -setnumber ax 1 ...
DefineConstant[ n = 4, angle = 0, ax = 1, ay = 2, az = 3 ];
len = Sqrt(ax * ax + ay * ay + az * az);
kx = ax / len; ky = ay / len; kz = az / len;
s = Sin(angle); c = 1 - Cos(angle);
// Columns of Q = I + s K + c K^2, K = [[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]].
q11 = 1 - c * (ky * ky + kz * kz); q12 = -s * kz + c * kx * ky; q13 = s * ky + c * kx * kz;
q21 = s * kz + c * kx * ky; q22 = 1 - c * (kx * kx + kz * kz); q23 = -s * kx + c * ky * kz;
q31 = -s * ky + c * kx * kz; q32 = s * kx + c * ky * kz; q33 = 1 - c * (kx * kx + ky * ky);
Point(1) = {0, 0, 0, 1};
line[] = Extrude {0.5 * q11, 0.5 * q21, 0.5 * q31} { Point{1}; Layers{10 * n}; };
face[] = Extrude {0.05 * q12, 0.05 * q22, 0.05 * q32} { Curve{line[1]}; Layers{n}; Recombine; };
body[] = Extrude {0.05 * q13, 0.05 * q23, 0.05 * q33} { Surface{face[1]}; Layers{n}; Recombine; };
// Lateral surfaces of the last extrusion follow the boundary curves of face[1]: the line, its
// end edge (face[3], the tip), the top edge, its start edge (face[2], the root).
Physical Surface("root", 1) = {body[5]};
Physical Surface("tip", 2) = {body[3]};
Physical Volume("beam", 3) = {body[1]};
Mesh.MshFileVersion = 4.1;
