#include "io/checkpoint_file.hpp"

#include <cstring>
#include <filesystem>

#include "io/case_error.hpp"
#include "io/run_control.hpp"

namespace crushlab {
namespace {
constexpr char kHashTag[8] = {'F', 'N', 'V', '1', 'A', '6', '4', '\0'};
}

std::size_t BinaryIn::size(std::size_t element_bytes) {
  std::uint64_t u = 0;
  read(reinterpret_cast<char*>(&u), sizeof u);
  const auto here = f_.tellg();
  f_.seekg(0, std::ios::end);
  const auto end = f_.tellg();
  f_.seekg(here);
  need(here >= 0 && end >= here && u <= static_cast<std::uint64_t>(end - here) / std::max<std::size_t>(1, element_bytes));
  return static_cast<std::size_t>(u);
}

void write_checkpoint_file(const std::string& path, const char (&magic)[8], const std::function<void(BinaryOut&)>& body) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw OutputError(tmp + ": cannot write checkpoint");
    f.write(magic, sizeof magic);
    BinaryOut out(f);
    body(out);
    const std::uint64_t h = out.hash();
    f.write(kHashTag, sizeof kHashTag);
    f.write(reinterpret_cast<const char*>(&h), sizeof h);
    f.write(magic, sizeof magic);  // trailer: the file is complete
    f.flush();
    if (!f) {
      f.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw OutputError(tmp + ": write failed (disk full?)");
    }
  }
  std::filesystem::rename(tmp, path);
  report_progress({"checkpoint", 0, 0, path});
  stop_if_requested("checkpoint " + path);  // an in-process run stops here, resumable (io/run_control.hpp)
}

void read_checkpoint_file(const std::string& path, const char (&magic)[8], const std::string& what,
                          const std::function<void(BinaryIn&)>& body, const std::string& hint) {
  // A checkpoint that cannot be read is bad input (exit 1), not an internal error: say so and how
  // to go on.
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CaseError(path + ": cannot open checkpoint" + hint);
  try {
    BinaryIn in(f, path + ": truncated or not a " + what);
    char m[8];
    in.need(static_cast<bool>(f.read(m, sizeof m)) && std::memcmp(m, magic, sizeof m) == 0);
    body(in);
    const std::uint64_t computed = in.hash();
    in.need(static_cast<bool>(f.read(m, sizeof m)));
    if (std::memcmp(m, kHashTag, sizeof m) == 0) {  // the format with the fields' hash
      std::uint64_t stored = 0;
      in.need(static_cast<bool>(f.read(reinterpret_cast<char*>(&stored), sizeof stored)));
      if (stored != computed)
        throw CaseError(path + ": damaged " + what + " (the hash of its fields differs from the stored one: a changed byte)" + hint);
      in.need(static_cast<bool>(f.read(m, sizeof m)));
    }
    in.need(std::memcmp(m, magic, sizeof m) == 0);
    f.peek();
    in.need(f.eof());  // nothing after the trailer
  } catch (const CaseError&) {
    throw;
  } catch (const CheckpointFormatError& e) {  // names the file
    throw CaseError(e.what() + hint);
  } catch (const std::exception& e) {  // a state the engine refuses, a bad_alloc from a damaged count
    throw CaseError(path + ": cannot be read as a " + what + ": " + e.what() + hint);
  }
}

}  // namespace crushlab
