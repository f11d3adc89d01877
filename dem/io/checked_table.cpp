#include "io/checked_table.hpp"

#include "io/results_folder.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace crushlab {
namespace {
std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}
}  // namespace

std::string exact_number(double v) {
  char b[40];
  for (int p = 6; p <= 17; ++p) {
    std::snprintf(b, sizeof b, "%.*g", p, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

namespace {
std::string exact(double v) { return exact_number(v); }
}  // namespace

toml::table parse_case_file(const std::string& path, std::string* text) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw CaseError(path + ": is a folder, not a case file");
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw CaseError(path + ": is not a regular file (a device or a pipe?), not a case file");
  std::ifstream in(path);
  if (!in) throw CaseError(path + ": cannot open case file" + (std::filesystem::exists(path, ec) ? "" : " (no such file)"));
  note_input_file(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string contents = ss.str();
  if (text) *text = contents;
  try {
    return toml::parse(contents, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw CaseError(s.str());
  }
}

std::string Range::describe() const {
  if (lo <= -1e299 && hi >= 1e299) return "finite numbers";
  auto fmt = [](double v) {
    if (v >= 1e299) return std::string("inf");
    if (v <= -1e299) return std::string("-inf");
    return exact(v);
  };
  return (lo_open || lo <= -1e299 ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open || hi >= 1e299 ? ")" : "]");
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

CheckedTable::CheckedTable(const toml::table& t, std::string file, std::string path, const KeySchema* schema)
    : table_(&t), file_(std::move(file)), path_(std::move(path)), schema_(schema) {}

void CheckedTable::declare(const std::string& key, bool is_table) {
  if (!schema_) return;
  const std::string kp = key_path(key);
  bool ok = schema_->find(kp) != nullptr;
  if (!ok && is_table) {  // a table is declared by its keys
    const std::string n = KeySchema::normalize(kp);
    for (const KeyDoc& d : schema_->keys())
      ok = ok || d.key.rfind(n + ".", 0) == 0 || d.key.rfind(n + "[].", 0) == 0;
  }
  if (!ok)
    throw std::logic_error("case reader of '" + schema_->kind() + "' reads key '" + kp +
                           "', which its key table does not declare");
  schema_->mark_read(kp);
}

void CheckedTable::deprecated_alias(const std::string& key, const std::string& old) {
  known_.insert(old);
  aliases_.push_back({key, old});
  if (table_->contains(old) && table_->contains(key))
    fail(old, "deprecated spelling of '" + key_path(key) + "': give only '" + key + "'");
  if (table_->contains(old))
    std::fprintf(stderr, "warning: %s: %s is deprecated, write %s\n", where(table_->get(old)).c_str(),
                 key_path(old).c_str(), key_path(key).c_str());
}

const toml::node* CheckedTable::lookup(const std::string& key) const {
  if (const toml::node* n = table_->get(key)) return n;
  for (const auto& [k, old] : aliases_)
    if (k == key) return table_->get(old);
  return nullptr;
}
std::string CheckedTable::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string CheckedTable::where(const toml::node* n) const {
  std::string s = file_;
  const auto& src = n ? n->source() : table_->source();
  if (src.begin.line > 0) s += ":" + std::to_string(src.begin.line);
  return s;
}

void CheckedTable::fail(const std::string& key, const std::string& problem) const {
  const toml::node* n = key.empty() ? nullptr : lookup(key);
  const std::string what = key.empty() ? path_ : key_path(key);  // empty: the file itself (a missing top-level table)
  throw CaseError(where(n) + ": " + (what.empty() ? "" : what + ": ") + problem);
}

bool CheckedTable::has(const std::string& key) const {
  known_.insert(key);  // a key asked about is a key of this table (listed when an unknown one is met)
  return lookup(key) != nullptr;
}

const toml::node* CheckedTable::get(const std::string& key, bool required, bool is_table) {
  known_.insert(key);
  const toml::node* n = lookup(key);
  declare(key, is_table);
  if (!n && required) fail("", "missing required key '" + key_path(key) + "'");
  return n;
}

const toml::node* CheckedTable::raw(const std::string& key) { return get(key, false); }

double CheckedTable::number(const std::string& key, Range r, std::optional<double> def) {
  const toml::node* n = get(key, !def.has_value());
  double v;
  if (!n) {
    v = *def;
  } else if (auto d = n->value<double>(); d && (n->is_floating_point() || n->is_integer())) {
    v = *d;
  } else {
    fail(key, "expected a number, got " + type_name(*n) +
                  " (allowed: " + r.describe() + ")");
  }
  if (!r.contains(v)) {
    fail(key, "value " + exact(v) + " is out of range (allowed: " + r.describe() + ")");
  }
  return v;
}

long CheckedTable::integer(const std::string& key, long lo, long hi, std::optional<long> def) {
  const toml::node* n = get(key, !def.has_value());
  long v;
  if (!n) {
    v = *def;
  } else if (n->is_integer()) {
    v = static_cast<long>(*n->value<int64_t>());
  } else {
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  if (v < lo || v > hi)
    fail(key, "value " + std::to_string(v) + " is out of range (allowed: [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "])");
  return v;
}

bool CheckedTable::boolean(const std::string& key, std::optional<bool> def) {
  const toml::node* n = get(key, !def.has_value());
  if (!n) return *def;
  if (!n->is_boolean()) fail(key, "expected true or false");
  return *n->value<bool>();
}

std::string CheckedTable::string(const std::string& key, std::optional<std::string> def,
                                 const std::vector<std::string>& allowed) {
  const toml::node* n = get(key, !def.has_value());
  std::string v;
  auto allowed_text = [&] {
    std::string a;
    for (const auto& s : allowed) a += (a.empty() ? "\"" : ", \"") + s + "\"";
    return a;
  };
  if (!n) {
    v = *def;
  } else if (n->is_string()) {
    v = *n->value<std::string>();
    for (unsigned char ch : v)  // names and paths end up in file headers and messages
      if (ch < 0x20 || ch == 0x7f)
        fail(key, "the string holds a control character (code " + std::to_string(int(ch)) +
                      "; allowed: printable text without newlines or tabs)");
  } else {
    fail(key, "expected a string" + (allowed.empty() ? std::string() : " (allowed: " + allowed_text() + ")"));
  }
  if (!allowed.empty()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == v;
    if (!ok) fail(key, "unknown value \"" + v + "\" (allowed: " + allowed_text() + ")");
  }
  return v;
}

std::vector<double> CheckedTable::elements(const std::string& key, const toml::node& n, Range r, bool integers,
                                           const std::string& what) const {
  const toml::array* a = n.as_array();
  const std::string allowed = " (allowed: " + r.describe() + " each)";
  if (!a) fail(key, "expected " + what + allowed);
  std::vector<double> out;
  for (const auto& e : *a) {
    auto d = e.value<double>();
    if (!d || (integers ? !e.is_integer() : !(e.is_floating_point() || e.is_integer()))) fail(key, "expected " + what + allowed);
    if (!r.contains(*d)) {
      fail(key, "element " + exact(*d) + " is out of range" + allowed);
    }
    out.push_back(*d);
  }
  return out;
}

std::vector<double> CheckedTable::numbers(const std::string& key, std::size_t count, Range r) {
  const std::string what = "an array of " + std::to_string(count) + " numbers";
  std::vector<double> v = elements(key, *get(key, true), r, false, what);
  if (v.size() != count) fail(key, "expected " + what + " (allowed: " + r.describe() + " each)");
  return v;
}

Vec3 CheckedTable::vec3(const std::string& key, std::optional<Vec3> def) {
  if (def && !has(key)) {
    get(key, false);
    return *def;
  }
  const auto v = numbers(key, 3, {-1e300, 1e300, false, false});
  return {v[0], v[1], v[2]};
}

std::vector<double> CheckedTable::number_list(const std::string& key, Range r, bool integers) {
  const toml::node* n = get(key, false);
  if (!n) return {};
  const std::string what = integers ? "a non-empty array of integers" : "a non-empty array of numbers";
  std::vector<double> v = elements(key, *n, r, integers, what);
  if (v.empty()) fail(key, "expected " + what + " (allowed: " + r.describe() + " each)");
  return v;
}

std::optional<CheckedTable> CheckedTable::table(const std::string& key) {
  const toml::node* n = get(key, false, true);
  if (!n) return std::nullopt;
  if (!n->is_table()) fail(key, "expected a table [" + key_path(key) + "]");
  return CheckedTable(*n->as_table(), file_, key_path(key), schema_);
}

std::vector<CheckedTable> CheckedTable::array_of_tables(const std::string& key) {
  std::vector<CheckedTable> out;
  const toml::node* n = get(key, false, true);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "expected an array of tables [[" + key_path(key) + "]]");
  for (std::size_t i = 0; i < a->size(); ++i)
    out.emplace_back(*(*a)[i].as_table(), file_, key_path(key) + "[" + std::to_string(i) + "]", schema_);
  return out;
}

void CheckedTable::finish() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!known_.count(key)) {
      std::string allowed;
      for (const auto& a : known_) allowed += (allowed.empty() ? "" : ", ") + a;
      throw CaseError(where(&v) + ": " + key_path(key) + ": unknown key (allowed here: " + allowed + ")");
    }
  }
}

}  // namespace crushlab
