// Bond property modifiers of the report's parameter studies (§3.4.1-3.4.3), each reproducible
// from a seed. They act on the intact bonds of a BondStore; strengths are changed for tension
// and shear alike (the report uses sigma_c = tau_c = sigma_pb).
#pragma once
#include <cstdint>
#include <vector>

#include "bonds/bond_store.hpp"

namespace crushlab {

// Normal distribution (report §3.4.1): strength = mean (1 + v N(0,1)), mean = the current
// strength of each bond, with a lower limit of 0.05 mean. The report's text ("these were
// overwritten by a random value drawn from a normal distribution ... A lower limit of 0.05 σ_pb
// was set for the random number") leaves two things open, both offered:
//  - draw: kOneFactor (default, the runs so far): one value per bond scales its normal and shear
//    strength alike; kIndependent: the normal and the shear strength drawn separately (PFC3D's
//    pb_nstrength and pb_sstrength are two properties);
//  - cut: kClip (default): a value below the limit is set to it (the mean rises a little:
//    +0.55 % at v = 0.5); kRedraw: drawn again until above it (the truncated normal, +3.4 %).
// band > 0 limits the factor to [max(0.05, 1 - band), 1 + band] (clipped or redrawn alike): the
// report's depleted "v = 0.25" series (§3.4.2: the remaining bonds randomised "as described in the
// previous section", "within ±0.5·μ around the mean"). Bonds flagged in `skip` (the depleted ones:
// "randomizing the remaining 90% or 80%") keep their strength; every bond draws its number(s)
// all the same, so that bond k's value depends only on the seed.
enum class StrengthDraw { kOneFactor, kIndependent };
enum class StrengthCut { kClip, kRedraw };
void randomize_strength_normal(BondStore& b, double cv, std::uint64_t seed, StrengthDraw draw = StrengthDraw::kOneFactor,
                               StrengthCut cut = StrengthCut::kClip, double band = 0.0,
                               const std::vector<std::uint8_t>* skip = nullptr);

// Depletion (report §3.4.2): each bond is depleted when a uniform random number in [0, 1) is
// below `fraction`; its strength (and, if asked, its stiffness) is set to 1% of the original.
// Returns the number of depleted bonds. `depleted` (optional) receives a flag per bond.
long deplete(BondStore& b, double fraction, std::uint64_t seed, bool stiffness_too,
             std::vector<std::uint8_t>* depleted = nullptr);

// Depletion, then randomisation of the remaining bonds uniformly within +-0.5 mean (one reading
// of report §3.4.2's "v = 0.25 and depleted" series, its standard deviation 0.29 mean; the text's
// own is the normal draw of v = 0.25 within ±0.5 mean: randomize_strength_normal with band 0.5).
long deplete_then_randomize(BondStore& b, double fraction, std::uint64_t seed, bool stiffness_too);

// Scaling of strengths and stiffnesses (report §3.4.3: 2x / 0.5x strength, 4x / 0.25x stiffness).
void scale_strength(BondStore& b, double factor);
void scale_stiffness(BondStore& b, double factor);

// Normal stiffness per unit area from the fracture energy Gamma (report Eq. 3-4): the energy
// stored in a bond at tensile failure, sigma^2 A / (2 k), equals Gamma A_new, with A_new = 2 A
// (two new crack faces of the bond section):  k = sigma^2 / (4 Gamma)  [Pa/m].
// (Report Eq. 4 as printed, K = 1/2 alpha^2 pi sigma^2 / (Gamma A_new), is not dimensionally a
// stiffness per area; this is its consistent reading. sigma = 465 MPa, Gamma = 50 J/m^2 give
// 1.08e15 Pa/m = 1081 GPa/mm, against the report's K_pb = 475 GPa/mm.)
double stiffness_from_fracture_energy(double strength, double gamma);

}  // namespace crushlab
