// Disc of diameter d (2D Brazilian test, plane stress) for the FEM grain stress verifier
// (crushlab fem, grain.dimension = 2, mesh.generator = "gmsh").
//
// Geometry: four quadrants of the disc, so that the mesh has nodes at the centre, on both
// coordinate axes and at the four points +-R e_x, +-R e_y (3-2-1 pins, point loads, metrics).
// Grading: for each load point R n_i with contact half-width a_i (chord half-length of the
// loaded arc) the element size is h_load within a_i + h_load of R n_i and grows linearly to
// h_far at distance a_i + h_load + grading (Distance + Threshold fields, Min over the loads).
// The triangles are recombined into quadrilaterals and subdivided (Mesh.RecombineAll = 1,
// Mesh.SubdivisionAlgorithm = 1: all quadrilaterals, about half the requested size), because
// the verifier uses FE_Q on quadrilaterals; deal.II puts the boundary on a SphericalManifold.
//
// Usage (defaults: 4 mm disc, loads at +-y):
//   gmsh meshes/disc.geo -2 -format msh22 -setnumber d 4e-3 -setnumber h_far 0.5e-3 \
//        -setnumber h_load 0.1e-3 -setnumber grading 1e-3 -setnumber cap_radius 0 -o disc.msh
// Arbitrary load points: -setstring load_file FILE, where FILE defines
//   load_points[] = {nx1, ny1, 0, a1, nx2, ny2, 0, a2, ...};   (unit directions, radii in m)
DefineConstant[
  d = {4e-3, Name "Parameters/diameter d [m]"},
  h_far = {0.5e-3, Name "Parameters/size far from the loads [m]"},
  h_load = {0.1e-3, Name "Parameters/size at the loads [m]"},
  grading = {1e-3, Name "Parameters/grading distance [m]"},
  cap_radius = {0, Name "Parameters/contact half-width of the default +-y loads [m]"},
  load_file = {"", Name "Parameters/file defining load_points[]"}
];
If (StrLen(load_file) > 0)
  Include Str(load_file);
Else
  load_points[] = {0, 1, 0, cap_radius, 0, -1, 0, cap_radius};
EndIf

R = d / 2;
c = newp; Point(c) = {0, 0, 0, h_far};
p[0] = newp; Point(p[0]) = { R, 0, 0, h_far};
p[1] = newp; Point(p[1]) = {0,  R, 0, h_far};
p[2] = newp; Point(p[2]) = {-R, 0, 0, h_far};
p[3] = newp; Point(p[3]) = {0, -R, 0, h_far};
For i In {0:3}
  radial[i] = newl; Line(radial[i]) = {c, p[i]};
EndFor
For i In {0:3}
  arc[i] = newl; Circle(arc[i]) = {p[i], c, p[(i + 1) % 4]};
EndFor
For i In {0:3}
  ll = newll; Curve Loop(ll) = {radial[i], arc[i], -radial[(i + 1) % 4]};
  quad[i] = news; Plane Surface(quad[i]) = {ll};
EndFor
Physical Curve(1) = {arc[]};
Physical Surface(1) = {quad[]};

n_loads = #load_points[] / 4;
For i In {0:n_loads - 1}
  nx = load_points[4 * i]; ny = load_points[4 * i + 1];
  a = load_points[4 * i + 3];
  nn = Sqrt(nx * nx + ny * ny);
  lp = newp; Point(lp) = {R * nx / nn, R * ny / nn, 0, h_load};
  Field[2 * i + 1] = Distance;
  Field[2 * i + 1].PointsList = {lp};
  Field[2 * i + 2] = Threshold;
  Field[2 * i + 2].InField = 2 * i + 1;
  Field[2 * i + 2].SizeMin = h_load;
  Field[2 * i + 2].SizeMax = h_far;
  Field[2 * i + 2].DistMin = a + h_load;
  Field[2 * i + 2].DistMax = a + h_load + grading;
  thresholds[i] = 2 * i + 2;
EndFor
Field[2 * n_loads + 1] = Min;
Field[2 * n_loads + 1].FieldsList = {thresholds[]};
Background Field = 2 * n_loads + 1;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm = 6;            // Frontal-Delaunay (8, Frontal-Delaunay for quads, segfaults in gmsh 4.8.4 here)
Mesh.RecombineAll = 1;
Mesh.SubdivisionAlgorithm = 1; // all quadrilaterals
Mesh.ElementOrder = 1;
