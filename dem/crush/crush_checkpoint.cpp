#include "crush/crush_checkpoint.hpp"

#include <cstring>
#include <fstream>

#include "io/checkpoint_file.hpp"

namespace crushlab {
namespace {

const char kMagic[8] = {'C', 'R', 'U', 'S', 'H', 'C', 'K', '3'};
const char kMagicCk2[8] = {'C', 'R', 'U', 'S', 'H', 'C', 'K', '2'};  // before gamma0 and the bond breaks

// One visitor for both directions keeps the field list in one place.
template <class IO>
void fields(IO& io, CrushTestResult& r, bool current_format = true) {
  io(r.index), io(r.seed), io(r.alpha0), io(r.beta0);
  if (current_format) io(r.gamma0);  // CK3
  io(r.alpha), io(r.beta), io(r.gamma);
  io(r.load_axis_in_grain.x), io(r.load_axis_in_grain.y), io(r.load_axis_in_grain.z);
  io(r.drop_settled), io(r.drop_time), io(r.drop_steps), io(r.drop_time_step);
  io(r.peak_force), io(r.peak_strain), io(r.strength);
  CrushCurveJudgement& j = r.judgement;
  io(j.valid), io(j.reason), io(j.peak), io(j.peak_force), io(j.peak_strain), io(j.drop_end), io(j.drop);
  io(j.broken_at_drop), io(j.break_jump);
  io(r.bonds), io(r.broken_tension), io(r.broken_shear), io(r.depleted), io(r.fragment_sizes);
  io(r.micrograins), io(r.steps), io(r.time_step_min), io(r.time_step_max), io(r.energy_relative_error);
  io(r.wall_seconds), io(r.particle_steps), io(r.final_position), io(r.bond_state), io(r.error);
  if (current_format) io(r.bond_break_strain), io(r.bond_platen_distance);  // CK3
  CrushRecord& s = r.record;
  for (std::vector<double>* v : {&s.strain, &s.displacement, &s.time, &s.force_top, &s.force_bottom,
                                 &s.force_difference, &s.broken_tension, &s.broken_shear, &s.broken,
                                 &s.strain_bonds, &s.released_bonds, &s.strain_contacts, &s.kinetic,
                                 &s.dissipated_local, &s.dissipated_slip, &s.work_top, &s.energy_residual})
    io(*v);
  for (PlatenContacts* c : {&r.contacts_at_peak, &r.contacts_at_half_peak}) c->visit(io);
}

}  // namespace

void visit_test_result(BinaryOut& o, CrushTestResult& r) { fields(o, r); }
void visit_test_result(BinaryIn& i, CrushTestResult& r) { fields(i, r); }

void write_test_checkpoint(const std::string& path, const CrushTestResult& r) {
  // the writer only reads the record
  write_checkpoint_file(path, kMagic, [&](BinaryOut& o) { fields(o, const_cast<CrushTestResult&>(r)); });
}

CrushTestResult read_test_checkpoint(const std::string& path, const std::string& hint) {
  CrushTestResult r;
  char head[8] = {};
  std::ifstream(path, std::ios::binary).read(head, sizeof head);
  const bool ck2 = std::memcmp(head, kMagicCk2, sizeof head) == 0;
  read_checkpoint_file(path, ck2 ? kMagicCk2 : kMagic, "crushlab crushing-test checkpoint",
                       [&](BinaryIn& i) { fields(i, r, !ck2); }, hint);
  return r;
}

}  // namespace crushlab
