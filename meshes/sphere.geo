// Ball of diameter d for the FEM grain stress verifier (crushlab fem, mesh.generator = "gmsh").
//
// Geometry: eight octant volumes of the ball (built-in kernel), so that the mesh has nodes at
// the centre, on the three coordinate axes and at the six poles +-R e_i (needed for the 3-2-1
// rigid-body pins, point loads and the axis metrics of fem_check/grain_problem.cpp).
// Grading: for each load point R n_i with contact radius a_i the element size is h_load within
// a_i + h_load of R n_i and grows linearly to h_far at distance a_i + h_load + grading
// (gmsh Distance + Threshold fields, Min over the loads, used as the background size field).
// The tetrahedra are split into hexahedra (Mesh.SubdivisionAlgorithm = 2: each tetrahedron
// into 4 hexahedra, so the final hexahedra are about half the requested size), because the
// verifier uses FE_Q on hexahedra; deal.II then puts the boundary on a SphericalManifold.
//
// Usage (defaults: 4 mm grain, loads at the poles +-z):
//   gmsh meshes/sphere.geo -3 -format msh22 -setnumber d 4e-3 -setnumber h_far 1e-3 \
//        -setnumber h_load 0.3e-3 -setnumber grading 1e-3 -setnumber cap_radius 0.35e-3 -o ball.msh
// Arbitrary load points: -setstring load_file FILE, where FILE defines
//   load_points[] = {nx1, ny1, nz1, a1, nx2, ny2, nz2, a2, ...};   (unit directions, radii in m)
DefineConstant[
  d = {4e-3, Name "Parameters/diameter d [m]"},
  h_far = {1e-3, Name "Parameters/size far from the loads [m]"},
  h_load = {0.3e-3, Name "Parameters/size at the loads [m]"},
  grading = {1e-3, Name "Parameters/grading distance [m]"},
  cap_radius = {0, Name "Parameters/contact radius of the default +-z loads [m]"},
  load_file = {"", Name "Parameters/file defining load_points[]"}
];
If (StrLen(load_file) > 0)
  Include Str(load_file);
Else
  load_points[] = {0, 0, 1, cap_radius, 0, 0, -1, cap_radius};
EndIf

R = d / 2;
c = newp; Point(c) = {0, 0, 0, h_far};
px = newp; Point(px) = { R, 0, 0, h_far};
py = newp; Point(py) = {0,  R, 0, h_far};
pz = newp; Point(pz) = {0, 0,  R, h_far};
mx = newp; Point(mx) = {-R, 0, 0, h_far};
my = newp; Point(my) = {0, -R, 0, h_far};
mz = newp; Point(mz) = {0, 0, -R, h_far};
xs[] = {px, mx}; ys[] = {py, my}; zs[] = {pz, mz};

// Radial lines centre -> pole.
lx[] = {newl, newl + 1}; Line(lx[0]) = {c, px}; Line(lx[1]) = {c, mx};
ly[] = {newl, newl + 1}; Line(ly[0]) = {c, py}; Line(ly[1]) = {c, my};
lz[] = {newl, newl + 1}; Line(lz[0]) = {c, pz}; Line(lz[1]) = {c, mz};
// Arcs between poles: axy[i*2+j] from xs[i] to ys[j], etc.
For i In {0:1}
  For j In {0:1}
    axy[2 * i + j] = newl; Circle(axy[2 * i + j]) = {xs[i], c, ys[j]};
    ayz[2 * i + j] = newl; Circle(ayz[2 * i + j]) = {ys[i], c, zs[j]};
    axz[2 * i + j] = newl; Circle(axz[2 * i + j]) = {xs[i], c, zs[j]};
  EndFor
EndFor
// Flat quarter discs in the three coordinate planes.
For i In {0:1}
  For j In {0:1}
    ll = newll; Curve Loop(ll) = {lx[i], axy[2 * i + j], -ly[j]};
    qxy[2 * i + j] = news; Plane Surface(qxy[2 * i + j]) = {ll};
    ll = newll; Curve Loop(ll) = {ly[i], ayz[2 * i + j], -lz[j]};
    qyz[2 * i + j] = news; Plane Surface(qyz[2 * i + j]) = {ll};
    ll = newll; Curve Loop(ll) = {lx[i], axz[2 * i + j], -lz[j]};
    qxz[2 * i + j] = news; Plane Surface(qxz[2 * i + j]) = {ll};
  EndFor
EndFor
// Eight spherical triangles and octant volumes.
For i In {0:1}
  For j In {0:1}
    For k In {0:1}
      ll = newll; Curve Loop(ll) = {axy[2 * i + j], ayz[2 * j + k], -axz[2 * i + k]};
      sph[4 * i + 2 * j + k] = news; Surface(sph[4 * i + 2 * j + k]) = {ll} In Sphere {c};
      sl = newsl; Surface Loop(sl) = {qxy[2 * i + j], qyz[2 * j + k], qxz[2 * i + k], sph[4 * i + 2 * j + k]};
      vol[4 * i + 2 * j + k] = newv; Volume(vol[4 * i + 2 * j + k]) = {sl};
    EndFor
  EndFor
EndFor
Physical Surface(1) = {sph[]};
Physical Volume(1) = {vol[]};

// Size field: Min over the loads of Threshold(Distance to the load point).
n_loads = #load_points[] / 4;
For i In {0:n_loads - 1}
  nx = load_points[4 * i]; ny = load_points[4 * i + 1]; nz = load_points[4 * i + 2];
  a = load_points[4 * i + 3];
  nn = Sqrt(nx * nx + ny * ny + nz * nz);
  lp = newp; Point(lp) = {R * nx / nn, R * ny / nn, R * nz / nn, h_load};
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
Mesh.Algorithm3D = 1;          // Delaunay
Mesh.Optimize = 1;
Mesh.SubdivisionAlgorithm = 2; // all hexahedra
Mesh.ElementOrder = 1;
