#include "io/key_table.hpp"

#include <cstdlib>
#include <stdexcept>

namespace crushlab {

std::optional<double> number_default(const std::string& def) {
  if (def == "required") return std::nullopt;
  char* end = nullptr;
  double v = std::strtod(def.c_str(), &end);
  if (*end == '/') v /= std::strtod(end + 1, &end);
  if (end == def.c_str() || *end != '\0') throw std::logic_error("key declaration: default '" + def + "' is not a number");
  return v;
}

std::optional<long> integer_default(const std::string& def) {
  if (def == "required") return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(def.c_str(), &end, 10);
  if (end == def.c_str() || *end != '\0') throw std::logic_error("key declaration: default '" + def + "' is not an integer");
  return v;
}

std::string integer_range_text(long lo, long hi) {
  auto text = [](long v) {
    if (v == (1L << 62)) return std::string("2^62");
    int e = 0;
    long p = 1;
    while (p < v && e < 18) p *= 10, ++e;
    return v >= 1'000'000 && p == v ? "1e" + std::to_string(e) : std::to_string(v);
  };
  return "[" + text(lo) + ", " + text(hi) + "]";
}

std::string quoted_words(const std::vector<std::string>& words) {
  std::string a;
  for (const auto& s : words) a += (a.empty() ? "\"" : ", \"") + s + "\"";
  return a;
}

}  // namespace crushlab
