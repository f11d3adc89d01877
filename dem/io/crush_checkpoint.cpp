#include "io/crush_checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

namespace crushlab {
namespace {

const char kMagic[8] = {'C', 'R', 'U', 'S', 'H', 'C', 'K', '1'};

// One visitor for both directions keeps the field list in one place.
template <class IO>
void fields(IO& io, CrushTestResult& r) {
  io(r.index), io(r.seed), io(r.alpha0), io(r.beta0), io(r.alpha), io(r.beta), io(r.gamma);
  io(r.load_axis_in_grain.x), io(r.load_axis_in_grain.y), io(r.load_axis_in_grain.z);
  io(r.drop_settled), io(r.drop_time), io(r.drop_steps), io(r.drop_time_step);
  io(r.peak_force), io(r.peak_strain), io(r.strength);
  CrushCurveJudgement& j = r.judgement;
  io(j.valid), io(j.reason), io(j.peak), io(j.peak_force), io(j.peak_strain), io(j.drop_end), io(j.drop);
  io(j.broken_at_drop), io(j.break_jump);
  io(r.bonds), io(r.broken_tension), io(r.broken_shear), io(r.depleted), io(r.fragment_sizes);
  io(r.micrograins), io(r.steps), io(r.time_step_min), io(r.time_step_max), io(r.energy_relative_error);
  io(r.wall_seconds), io(r.particle_steps), io(r.final_position), io(r.bond_state), io(r.error);
  CrushSeries& s = r.series;
  for (std::vector<double>* v : {&s.strain, &s.displacement, &s.time, &s.force_top, &s.force_bottom,
                                 &s.force_difference, &s.broken_tension, &s.broken_shear, &s.broken,
                                 &s.strain_bonds, &s.released_bonds, &s.strain_contacts, &s.kinetic,
                                 &s.dissipated_local, &s.dissipated_slip, &s.work_top, &s.energy_residual})
    io(*v);
}

struct Writer {
  std::ofstream& f;
  template <class T>
  void operator()(const T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      f.write(reinterpret_cast<const char*>(&v), sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      size(v.size());
      f.write(v.data(), static_cast<std::streamsize>(v.size()));
    } else {  // vectors of arithmetic values or Vec3
      size(v.size());
      f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])));
    }
  }
  void size(std::size_t n) {
    const std::uint64_t u = n;
    f.write(reinterpret_cast<const char*>(&u), sizeof u);
  }
};

struct Reader {
  std::ifstream& f;
  const std::string& path;
  void need(bool ok) const {
    if (!ok) throw std::runtime_error(path + ": truncated or not a crushlab crushing-test checkpoint");
  }
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      need(static_cast<bool>(f.read(reinterpret_cast<char*>(&v), sizeof v)));
    } else if constexpr (std::is_same_v<T, std::string>) {
      v.resize(size());
      need(static_cast<bool>(f.read(v.data(), static_cast<std::streamsize>(v.size()))));
    } else {
      v.resize(size());
      need(static_cast<bool>(f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(v[0])))));
    }
  }
  std::size_t size() {
    std::uint64_t u = 0;
    need(static_cast<bool>(f.read(reinterpret_cast<char*>(&u), sizeof u)) && u < (1ull << 34));
    return static_cast<std::size_t>(u);
  }
};

}  // namespace

void write_test_checkpoint(const std::string& path, const CrushTestResult& r) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(tmp + ": cannot write checkpoint");
    f.write(kMagic, sizeof kMagic);
    Writer w{f};
    fields(w, const_cast<CrushTestResult&>(r));  // the writer only reads
    f.write(kMagic, sizeof kMagic);  // trailer: the file is complete
    if (!f) throw std::runtime_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

CrushTestResult read_test_checkpoint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open checkpoint");
  char m[8];
  Reader rd{f, path};
  rd.need(static_cast<bool>(f.read(m, sizeof m)) && std::memcmp(m, kMagic, sizeof m) == 0);
  CrushTestResult r;
  fields(rd, r);
  rd.need(static_cast<bool>(f.read(m, sizeof m)) && std::memcmp(m, kMagic, sizeof m) == 0);
  return r;
}

}  // namespace crushlab
