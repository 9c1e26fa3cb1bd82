// A bean-shaped object (lengths in mm): an ellipsoid bean of 30 x 20 x 16 mm, cut flat at
// z = -5 mm (the "base", which rests on a fixed table) and at z = +5 mm (the "top", which a
// flat indenter presses). One volume, "bean", meshed with tetrahedra of about 2.2 mm.
// The mesh shipped beside this file, bean.msh, was made from it with Gmsh 4.8.4:
//
//   gmsh -3 bean.geo -format msh41 -o bean.msh
//
// (add -bin for a binary file; rheosim reads both). scenarios/press_bean.json uses it, with
// scale_m = 0.001 to turn millimetres into metres. A single smooth solid keeps the mesh free
// of slivers: the lightest lumped point is a quarter of the median one, which keeps the
// stable time step near that of a lattice (two fused ellipsoids gave a seam with 80 times
// lighter points and a 100 times smaller step).
SetFactory("OpenCASCADE");
Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {15, 10, 8}} { Volume{1}; }
Box(2) = {-40, -40, -5, 80, 80, 10};
BooleanIntersection(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
Mesh.MeshSizeMin = 2.2;
Mesh.MeshSizeMax = 2.2;
Physical Volume("bean") = {3};
Physical Surface("base") = Surface In BoundingBox{-100, -100, -5.01, 100, 100, -4.99};
Physical Surface("top") = Surface In BoundingBox{-100, -100, 4.99, 100, 100, 5.01};
