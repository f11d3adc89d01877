#include "setup/bond_variation.hpp"

#include "bonds/bond_modifiers.hpp"

namespace crushlab {

const Keywords<StrengthDraw>& strength_draw_keywords() {
  static const Keywords<StrengthDraw> k = {{"one_factor", StrengthDraw::kOneFactor}, {"independent", StrengthDraw::kIndependent}};
  return k;
}
const Keywords<StrengthCut>& strength_cut_keywords() {
  static const Keywords<StrengthCut> k = {{"clip", StrengthCut::kClip}, {"redraw", StrengthCut::kRedraw}};
  return k;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

Keys<BondVariation> bond_variation_keys(const std::string& p) {
  using V = BondVariation;
  return {
      number(p + "strength_scale", &V::strength_scale, positive(), "1", "§3.4.3: all bond strengths × this (report: 2 or 0.5)"),
      number(p + "stiffness_scale", &V::stiffness_scale, positive(), "1", "§3.4.3: all bond stiffnesses × this (report: 4 or 0.25)"),
      number(p + "depleted_fraction", &V::depleted_fraction, left_closed(0.0, 1.0), "0", "§3.4.2: fraction of bonds whose strength is set to 1%"),
      flag(p + "deplete_stiffness", &V::deplete_stiffness, "false", "deplete the stiffness too (series B of report Table 5)",
           "needs depleted_fraction > 0"),
      flag(p + "randomize_after_depletion", &V::randomize_after_depletion, "false", "the other bonds uniform in ±0.5 mean (one reading of report §3.4.2's depleted \"v = 0.25\" series, s.d. 0.29 mean; "
           "the text's own: strength_cv = 0.25 with strength_band = 0.5)",
           "needs depleted_fraction > 0; not with strength_cv"),
      number(p + "strength_cv", &V::strength_cv, closed(0.0, 5.0), "0", "§3.4.1: normal distribution, coefficient of variation v, cut at 0.05 mean"),
      choice(p + "strength_draw", &V::strength_draw, strength_draw_keywords(), "one_factor",
             "strength_cv: one_factor (one value per bond scales its normal and shear strength) or independent "
             "(the two drawn separately, as PFC3D's pb_nstrength and pb_sstrength could be); the report does not say"),
      choice(p + "strength_cut", &V::strength_cut, strength_cut_keywords(), "clip",
             "strength_cv: a value below 0.05 mean (or outside the band) is clip (set to the limit) or redraw (drawn again: a truncated normal); "
             "the report: \"a lower limit of 0.05 σ_pb was set for the random number\""),
      number(p + "strength_band", &V::strength_band, closed(0.0, 0.95), "0",
             "strength_cv: > 0 limits the draw to (1 ± band) × mean (clipped or redrawn as strength_cut says): report §3.4.2's depleted "
             "\"v = 0.25\" series, \"within ±0.5·μ around the mean\" (0.5); 0: only the lower limit 0.05 mean. With depleted_fraction, "
             "strength_cv randomises the bonds that are not depleted (\"the remaining 90% or 80%\")"),
  };
}

BondVariation read_bond_variation(CheckedTable& vt) {
  BondVariation v;
  read_keys(vt, bond_variation_keys(KeySchema::normalize(vt.path()) + "."), v);
  if (v.randomize_after_depletion && v.strength_cv > 0)
    vt.fail("strength_cv", "give either randomize_after_depletion or strength_cv, not both");
  for (const char* k : {"strength_draw", "strength_cut", "strength_band"})
    if (vt.has(k) && v.strength_cv == 0.0) vt.fail(k, "applies to strength_cv > 0 only");
  if ((v.deplete_stiffness || v.randomize_after_depletion) && v.depleted_fraction == 0.0)
    vt.fail("depleted_fraction", "deplete_stiffness / randomize_after_depletion need depleted_fraction > 0");
  return v;
}

long apply_bond_variation(BondStore& bonds, const BondVariation& bv, std::uint64_t seed) {
  long depleted = 0;
  if (bv.strength_scale != 1.0) scale_strength(bonds, bv.strength_scale);
  if (bv.stiffness_scale != 1.0) scale_stiffness(bonds, bv.stiffness_scale);
  std::vector<std::uint8_t> flags;  // the depleted bonds, which strength_cv leaves alone
  if (bv.depleted_fraction > 0) {
    depleted = bv.randomize_after_depletion
                   ? deplete_then_randomize(bonds, bv.depleted_fraction, splitmix64(seed + 1), bv.deplete_stiffness)
                   : deplete(bonds, bv.depleted_fraction, splitmix64(seed + 1), bv.deplete_stiffness, &flags);
  }
  if (bv.strength_cv > 0)
    randomize_strength_normal(bonds, bv.strength_cv, splitmix64(seed + 2), bv.strength_draw, bv.strength_cut, bv.strength_band,
                              flags.empty() ? nullptr : &flags);
  return depleted;
}

}  // namespace crushlab
