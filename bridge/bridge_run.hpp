// The DEM <-> FEM comparison of a crushing series (`crushlab bridge <case.toml>`; issue 15 step 2;
// the report's §1.5 question: what does Jaeger's σ = F/D² mean for a grain loaded through a few
// micrograins?), as its steps:
//
//   read_dem_series     the valid tests of a crushlab crush results folder (crush/crush_results.hpp,
//                       crush's own reader) and, per test, the
//                       platen contacts at the peak (or at half of it): contact point, force
//                       vector, micrograin radius, relative to the grain's centroid
//   read_material       E and ν of the continuum grain (a uniaxial calibrate folder, or given);
//                       σ_t of a Brazilian calibrate folder when given
//   contact_set         each platen contact becomes a cap on the sphere of diameter D at the
//                       direction of its contact point from the centroid, radius = radius_factor ×
//                       the micrograin's radius, carrying the DEM force vector (with its friction
//                       part); contacts that would pull are left out; the set is put in equilibrium
//                       by the smallest corrections δF_i = λ + μ × x_i (least squares) that null
//                       its force and moment on the sphere (the DEM set at one instant is not
//                       quite balanced: the platens differ by the grain's inertia, and the points
//                       move onto the sphere)
//   stress_profile      (with profile.crush_case) one test replayed from its case and seed to its
//                       half-peak record (the replay must give the recorded platen force): the DEM
//                       stress increment since the start of the compression in measurement spheres
//                       on the loading axis (Love–Weber), against the FEM of the same contacts
//   solve_fem           one FEM problem per test (fem_check/fem_command.hpp: ContactsCase ->
//                       GrainResults), solved in this process one after the other (the verifier is
//                       linked; no process, no text in between); a killed run continues with
//                       --resume, solved tests are kept in <dir>.checkpoint/fem/; each test's case
//                       file is kept for `crushlab fem` / `mpirun -np N crushlab-fem`
//   coefficients        per test c = σ / (F/D²) with F the top platen force at that moment: the
//                       largest principal stress at the centre, the largest transverse stress on
//                       the axis of the largest top contact, the largest principal tension away
//                       from the loads
//   weibull             Weibull fits of Jaeger's F/D² and of the FEM strength c_away F/D² over the
//                       tests (only with load.at = "peak"); F_pred = σ_t D² / c_away against the
//                       measured peak
//   write_report        bridge_report.md, summary.json, tests.csv, SVG plots, fem/test_NNNN/,
//                       stress_profile.csv/.svg and profile/test_NNNN/ (its FEM)
#pragma once
#include <string>
#include <vector>

#include "core/vec3.hpp"

#include "bridge_case.hpp"
#include "io/run_options.hpp"

namespace crushlab {

struct BridgeOptions : RunOptions {};

std::string run_bridge(const BridgeCase& c, const BridgeOptions& o);

// The smallest corrections (least squares) that make forces f_i at points x_i balanced in force
// and moment about the origin: f_i + λ + μ × x_i. Returns the corrected forces.
std::vector<Vec3> balance_forces(const std::vector<Vec3>& x, const std::vector<Vec3>& f);

}  // namespace crushlab
