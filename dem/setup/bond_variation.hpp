// Bond property variations of the report's parameter series (§3.4.1-3.4.3), shared by the
// protocols that build bonded grains (single-grain crushing, oedometer): the case keys, their
// documentation and their application to a grain's bonds with the grain's own seed, in this order:
// scaling, depletion (+ randomisation), normal distribution.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "bonds/bond_modifiers.hpp"
#include "bonds/bond_store.hpp"
#include "io/checked_table.hpp"
#include "io/key_docs.hpp"
#include "io/key_table.hpp"

namespace crushlab {

struct BondVariation {
  double strength_scale = 1.0, stiffness_scale = 1.0;  // §3.4.3
  double depleted_fraction = 0.0;                      // §3.4.2: strength -> 1%
  bool deplete_stiffness = false;                      //   ... and the stiffness too
  bool randomize_after_depletion = false;              //   rest uniform in +-0.5 mean
  double strength_cv = 0.0;                            // §3.4.1: normal, cut at 0.05 mean
  StrengthDraw strength_draw = StrengthDraw::kOneFactor;  //   one factor for normal and shear, or two
  StrengthCut strength_cut = StrengthCut::kClip;          //   below the cut: clipped or redrawn
  double strength_band = 0.0;                             //   > 0: the draw within (1 +- band) mean
};

const Keywords<StrengthDraw>& strength_draw_keywords();
const Keywords<StrengthCut>& strength_cut_keywords();

// The keys of one [bond_variation] table (all optional), under `prefix`.
Keys<BondVariation> bond_variation_keys(const std::string& prefix);
// Reads them from `t` and checks their combination.
BondVariation read_bond_variation(CheckedTable& t);

// Applies the variation to every bond of `bonds` (random choices from `seed`); returns the
// number of depleted bonds.
long apply_bond_variation(BondStore& bonds, const BondVariation& v, std::uint64_t seed);

// SplitMix64: the seed of a sub-stream (test i of a series, grain k of a specimen).
std::uint64_t splitmix64(std::uint64_t x);

}  // namespace crushlab
