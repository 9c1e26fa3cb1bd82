// Test fixture: a structured 3 x 2 x 2 box of unit hexahedra (4 x 3 x 3 nodes), extruded in
// layers and recombined; "base" is the face z = 0, "top" the face z = 2.
// Regenerate (from this directory):
//   gmsh -3 box_hex.geo -format msh41 -o box_hex.msh
//   gmsh -3 box_hex.geo -format msh41 -bin -o box_hex_bin.msh
Point(1) = {0, 0, 0, 1};
line[] = Extrude {3, 0, 0} { Point{1}; Layers{3}; };
face[] = Extrude {0, 2, 0} { Line{line[1]}; Layers{2}; Recombine; };
body[] = Extrude {0, 0, 2} { Surface{face[1]}; Layers{2}; Recombine; };
Physical Volume("body") = {body[1]};
Physical Surface("base") = {face[1]};
Physical Surface("top") = {body[0]};
