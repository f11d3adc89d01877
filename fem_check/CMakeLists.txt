# fem_check: deal.II + PETSc + gmsh grain stress verifier (issue: fem_check). Not built yet; the
# top-level CMakeLists already finds deal.II, PETSc and gmsh for it.
