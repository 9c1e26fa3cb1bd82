// Test fixture: a 2 x 1 x 1 box of two unit cubes, "soft" (x < 1) and "hard" (x > 1),
// meshed with tetrahedra; "base" is the face z = 0, "top" the face z = 1.
// Regenerate (from this directory):
//   gmsh -3 box_tet.geo -format msh41 -o box_tet.msh
//   gmsh -3 box_tet.geo -format msh41 -bin -o box_tet_bin.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0, 0, 1, 1, 1};
BooleanFragments{ Volume{1}; Delete; }{ Volume{2}; Delete; }
Mesh.MeshSizeMax = 0.5;
Mesh.MeshSizeMin = 0.5;
Physical Volume("soft") = {1};
Physical Volume("hard") = {2};
Physical Surface("base") = Surface In BoundingBox{-0.1, -0.1, -0.1, 2.1, 1.1, 0.1};
Physical Surface("top") = Surface In BoundingBox{-0.1, -0.1, 0.9, 2.1, 1.1, 1.1};
