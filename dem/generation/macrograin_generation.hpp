// Macrograin generation (report §2, steps 1-6; after PFC3D's bonded-specimen procedure,
// Itasca 2003), reproducible from a seed:
//  1. a cube is filled with micrograins, diameters uniform in [d_min, d_max]; their number is
//     chosen for the target void ratio; they are placed at random at half size, grown to full
//     size and equilibrated without friction (contact stiffness modulus 10 MPa);
//  2. isotropic stress of 1 kPa, installed either by six servo walls (the report's text: "the
//     container walls are moved until the stress in all 3 directions is the same") or, as in
//     Potyondy & Cundall (2004, §3.1, bonded-particle genesis), in the fixed box of step 1 by
//     scaling all radii by one factor per servo step (`isotropic_stress_method`);
//  3. floaters (balls with fewer than 3 contacts) are grown until they have 3;
//  4. parallel bonds at all contacts;
//  5. trimmed to a sphere of diameter D centred in the box (balls not entirely inside removed);
//     or, for material specimens (`grain.shape = "cylinder"`), to a cylinder of diameter D and
//     height H <= D along z;
//  6. the geometry (centres, radii, bonds) is exported to a grain file.
#pragma once
#include <cstdint>
#include <string>

#include "contact/contact_model.hpp"
#include "core/material.hpp"
#include "core/vec3.hpp"
#include "io/grain_file.hpp"

namespace crushlab {

struct GenerationSpec {
  std::string name;
  double diameter = 4e-3;          // D of the macrograin [m]
  double d_min = 0.4e-3, d_max = 0.6e-3;  // micrograin diameters [m]
  double void_ratio = 0.54;        // target void ratio of the box fill
  double isotropic_stress = 1e3;   // [Pa]
  double box_margin = 0.0;         // box side = D + 2 d_max + margin [m]
  double core_diameter = 0.0;      // measurement sphere for e_core; 0: D/2
  std::uint64_t seed = 1;
  // Step 5 rule: remove balls not entirely inside the sphere (report text; default), or keep
  // every ball whose centre is inside (closer to report Table 2's micrograin counts).
  bool trim_by_centre = false;
  // Step 5 shape: the sphere of diameter D (a macrograin), or a cylinder of diameter D and
  // height `height` (<= D) along z, centred in the box (a material specimen).
  bool cylinder = false;
  double height = 0;
  bool height_box = false;  // the cylinder spans the box of step 1 along z: its ends are the box walls (flat)
  // Step 2: servo walls (box moves, radii fixed) or radius scaling (box fixed, radii scaled).
  enum class IsotropicMethod { kWalls, kRadiusScaling } isotropic_method = IsotropicMethod::kRadiusScaling;
  double stress_tolerance = 0.01;  // radius scaling: |mean wall stress - target| / target
  Material material;               // generation contacts (report: 10 MPa), frictionless
  // The generation contacts' law. Hertz (default; the committed grains): material.young_modulus is
  // the Hertz modulus E of the balls. Linear (the report's PFC3D 3.1 reading, issue 29 item 1): the
  // "contact stiffness modulus" is PFC's E_c and each ball's springs are k_n = k_s = 4 R̄ E_c
  // (Potyondy & Cundall 2004, Itasca's BPM convention k_n = 4 R E_c), R̄ = (d_min + d_max) / 4
  // the mean radius, in series at a contact (2 R̄ E_c for two balls): linear_ball_stiffness().
  NormalLaw contact_law = NormalLaw::kHertz;
  bool progress = true;
  double linear_ball_stiffness() const { return 4.0 * 0.25 * (d_min + d_max) * material.young_modulus; }
};

struct GenerationReport {
  long box_balls = 0;              // step 1
  double box_void_ratio = 0;       // after step 2
  double servo_deviation = 0;      // max |sigma - target| / target at the end of step 2 (any wall)
  Vec3 axis_stress;                // mean stress of the two walls of each axis after step 2 [Pa]
  double radius_factor = 1.0;      // radius scaling: product of the step-2 factors
  // shape of the radius distribution before and after step 2: max/min ratio, coefficient of
  // variation (radius scaling must leave both unchanged)
  double ratio_before = 0, ratio_after = 0, cv_before = 0, cv_after = 0;
  long floaters = 0, floater_iterations = 0;  // step 3
  double max_growth = 0;           // largest relative radius increase of a floater
  int min_contacts = 0;            // fewest ball-ball contacts of any ball after step 3
  long micrograins = 0;            // after trimming
  double micrograin_volume = 0;    // [m^3]
  long contacts = 0, bonds = 0;    // inside the grain (each contact counted once)
  double core_void_ratio = 0, core_diameter = 0;
  long steps = 0;
};

GenerationReport generate_macrograin(const GenerationSpec& spec, GrainGeometry& out);
// The box of step 1: its side and the micrograins it will hold (before anything is allocated);
// check_generation_size refuses a box larger than this machine's memory (CaseError; also sizes
// that overflow).
double box_side(const GenerationSpec& spec);
double box_micrograins(const GenerationSpec& spec);
void check_generation_size(const GenerationSpec& spec);

// Steps 1-4 once, then step 5 by both rules (for the Table 2 study): [0] inside, [1] centre.
// Each equals generate_macrograin with that trim.
struct TrimmedGrains {
  GenerationReport report[2];
  GrainGeometry grain[2];
};
TrimmedGrains generate_macrograin_both_trims(const GenerationSpec& spec);

}  // namespace crushlab
