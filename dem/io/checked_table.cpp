#include "io/checked_table.hpp"

#include "io/results_folder.hpp"

#include <algorithm>
#include <cctype>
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

CaseOverride parse_case_override(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos)
    throw CaseError("command line: --set expects key.path=value (e.g. --set bond.tensile_strength=930e6), got '" + arg + "'");
  CaseOverride o{arg.substr(0, eq), arg.substr(eq + 1)};
  bool ok = !o.key.empty() && o.key.front() != '.' && o.key.back() != '.' && o.key.find("..") == std::string::npos;
  for (unsigned char ch : o.key) ok = ok && (std::isalnum(ch) || ch == '_' || ch == '-' || ch == '.' || ch == '[' || ch == ']');
  for (unsigned char ch : o.value) ok = ok && ch >= 0x20 && ch != 0x7f;
  if (!ok)
    throw CaseError("command line: " + o.origin() + ": not a key path and a one-line value (allowed: bare keys of letters, "
                    "digits, _ and - joined by '.', an element of an array of tables as name[i])");
  return o;
}

std::vector<std::string> override_list(const CaseOverrides& overrides) {
  std::vector<std::string> out;
  for (const CaseOverride& o : overrides) out.push_back(o.key + "=" + o.value);
  return out;
}

namespace {
// One step of a key path: "grain[1]" -> {"grain", 1}; "count" -> {"count", -1}.
struct KeyStep {
  std::string key;
  long index = -1;
};

std::vector<KeyStep> key_steps(const CaseOverride& o) {
  std::vector<KeyStep> out;
  std::size_t at = 0;
  while (at <= o.key.size()) {
    const std::size_t dot = std::min(o.key.find('.', at), o.key.size());
    std::string part = o.key.substr(at, dot - at);
    KeyStep s;
    if (const std::size_t b = part.find('['); b != std::string::npos) {
      const std::string digits = part.substr(b + 1, part.size() - b - 2);
      if (part.back() != ']' || digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6)
        throw CaseError("command line: " + o.origin() + ": '" + part + "': an array element is written name[i] (i = 0, 1, ...)");
      s.index = std::stol(digits);
      part = part.substr(0, b);
    }
    if (part.empty() || part.find_first_of("[]") != std::string::npos)
      throw CaseError("command line: " + o.origin() + ": '" + o.key + "' is not a key path");
    s.key = part;
    out.push_back(s);
    at = dot + 1;
  }
  return out;
}

// The override's value as a one-key TOML table {v = value} whose node carries the override as
// its source; `toml_text` receives the value as TOML text (a bare string quoted).
toml::table override_value(const CaseOverride& o, std::string& toml_text) {
  toml_text = o.value;
  try {
    toml::table t = toml::parse("v = " + o.value, o.origin());
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
  }
  std::ostringstream quoted;
  quoted << toml::value<std::string>(o.value);
  toml_text = quoted.str();
  return toml::parse("v = " + toml_text, o.origin());
}

// Byte offset of a (1-based line, 1-based column in code points) position of `text`.
std::size_t text_offset(const std::string& text, const toml::source_position& p) {
  std::size_t at = 0;
  for (toml::source_index line = 1; line < p.line && at < text.size(); ++line) at = text.find('\n', at) + 1;
  for (toml::source_index col = 1; col < p.column && at < text.size(); ++col)
    do ++at;
    while (at < text.size() && (static_cast<unsigned char>(text[at]) & 0xC0) == 0x80);
  return at;
}

struct TextEdit {
  std::size_t from, to;
  std::string with;
};

// Applies one override to `root` (read from `text`), and notes the edit of the text that does the same.
TextEdit apply_override(toml::table& root, const std::string& file, const std::string& text, const CaseOverride& o) {
  const std::vector<KeyStep> steps = key_steps(o);
  std::string value_text;
  toml::table value = override_value(o, value_text);
  const std::string where = o.origin() + ": ";
  toml::table* t = &root;
  std::size_t existing = 0;  // the steps that name tables of the file
  std::string path;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) {
    const KeyStep& s = steps[i];
    path += (path.empty() ? "" : ".") + s.key;
    toml::node* n = t->get(s.key);
    if (!n) {
      if (s.index >= 0) throw CaseError(where + file + " has no [[" + path + "]] tables");
      toml::table empty = std::move(*toml::parse("v = {}", o.origin()).get_as<toml::table>("v"));
      n = t->insert(s.key, std::move(empty)).first->second.as_table();
    } else if (existing == i && !(n->source().path && n->source().path->rfind("--set ", 0) == 0)) {
      ++existing;  // a table of the file (not one an earlier override added)
    }
    if (s.index >= 0) {
      toml::array* a = n->as_array();
      if (!a || !a->is_array_of_tables()) throw CaseError(where + path + " is not an array of tables [[" + path + "]] in " + file);
      if (s.index >= static_cast<long>(a->size()))
        throw CaseError(where + file + " has " + std::to_string(a->size()) + " [[" + path + "]] tables (index 0 to " +
                        std::to_string(a->size() - 1) + ")");
      n = a->get(static_cast<std::size_t>(s.index));
      path += "[" + std::to_string(s.index) + "]";
    }
    if (!n->is_table()) throw CaseError(where + path + " is not a table in " + file + ": it holds a value");
    t = n->as_table();
  }
  const KeyStep& leaf = steps.back();
  if (leaf.index >= 0) throw CaseError(where + "an index names an element of an array of tables; a value is set whole (key = [...])");
  TextEdit e;
  if (const toml::node* n = t->get(leaf.key); n && existing + 1 == steps.size()) {
    if (n->is_table() || n->is_array_of_tables())
      throw CaseError(where + o.key + " is a table in " + file + "; --set sets one value (key.path=value)");
    e = {text_offset(text, n->source().begin), text_offset(text, n->source().end), value_text};
  } else {
    // A key the file does not give: added under the header of the deepest table it has.
    const toml::table* anchor = &root;
    for (std::size_t i = 0; i < existing; ++i) {
      const toml::node* n = anchor->get(steps[i].key);
      anchor = (steps[i].index >= 0 ? n->as_array()->get(static_cast<std::size_t>(steps[i].index)) : n)->as_table();
    }
    std::string rest;
    for (std::size_t i = existing; i < steps.size(); ++i) rest += (rest.empty() ? "" : ".") + steps[i].key;
    std::size_t at = 0;
    if (anchor != &root) {
      at = text_offset(text, {anchor->source().begin.line, 1});
      if (text.compare(text.find_first_not_of(" \t", at), 1, "[") != 0)
        throw CaseError(where + "cannot add the key to " + file + "'s text (its table is not written as a [header]); write it in the case file");
      at = std::min(text.find('\n', at), text.size());
      e = {at, at, "\n" + rest + " = " + value_text};
    } else {
      e = {0, 0, rest + " = " + value_text + "\n"};
    }
  }
  toml::node& v = *value.get("v");
  v.visit([&](auto& x) { t->insert_or_assign(leaf.key, std::move(x)); });
  return e;
}
}  // namespace

toml::table parse_case_file(const std::string& path, std::string* text, const CaseOverrides& overrides) {
  std::error_code ec;
  refuse_non_regular_input(path, "a case file");
  std::ifstream in(path);
  if (!in) throw CaseError(path + ": cannot open case file" + (std::filesystem::exists(path, ec) ? "" : " (no such file)"));
  // A case (or study) file is a page of keys; its data (grains, meshes, specimens) are files it names.
  // The cap refuses a wrong file (a grain or a log passed as the case) before it is parsed.
  constexpr std::uintmax_t kMaxCaseFileBytes = 1u << 20;
  if (const std::uintmax_t size = std::filesystem::file_size(path, ec); !ec && size > kMaxCaseFileBytes)
    throw CaseError(path + ": is " + std::to_string(size) + " bytes; a case or study file holds at most " +
                    std::to_string(kMaxCaseFileBytes) + " bytes (1 MiB) of keys (the data it uses belong in the files it names)");
  note_input_file(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string contents = ss.str();
  if (text) *text = contents;
  toml::table root;
  try {
    root = toml::parse(contents, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw CaseError(s.str());
  }
  if (overrides.empty()) return root;
  std::vector<TextEdit> edits;
  std::string listed;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (overrides[j].key == overrides[i].key) throw CaseError("command line: " + overrides[i].origin() + ": " + overrides[i].key + " is set twice");
    edits.push_back(apply_override(root, path, contents, overrides[i]));
    listed += " " + overrides[i].origin();
  }
  std::string as_run = contents;
  std::stable_sort(edits.begin(), edits.end(), [](const TextEdit& a, const TextEdit& b) { return a.from > b.from; });
  for (const TextEdit& e : edits) as_run.replace(e.from, e.to - e.from, e.with);
  as_run = "# crushlab: " + path + " as run with" + listed + "\n" + as_run;
  bool same = false;
  try {
    same = toml::parse(as_run, path) == root;
  } catch (const toml::parse_error&) {
  }
  if (!same)
    throw CaseError("command line:" + listed + ": cannot write the override into " + path +
                    "'s text (a key defined by an inline table or a dotted key?); write it in the case file");
  if (text) *text = as_run;
  return root;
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
  if (src.path && src.path->rfind("--set ", 0) == 0) return *src.path;  // a value of a command-line override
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

CheckedTable CheckedTable::section(const std::string& key, const std::string& missing) {
  if (std::optional<CheckedTable> t = table(key)) return *t;
  if (!missing.empty()) fail("", missing);
  static const toml::table empty;
  return CheckedTable(empty, file_, key_path(key), schema_);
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

// True if `s` is valid UTF-8 without a control character: C0 (< 0x20), DEL and C1 (U+0080..U+009F,
// encoded C2 80..C2 9F) — a name ends up in file headers and terminal output, where a control
// character would end a record or move the cursor, and an invalid byte sequence garbles both.
bool printable_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) return false;
    if (c < 0x80) { ++i; continue; }
    const int len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    if (len == 0 || i + static_cast<std::size_t>(len) > s.size()) return false;
    unsigned cp = c & (len == 2 ? 0x1fu : len == 3 ? 0x0fu : 0x07u);
    for (int k = 1; k < len; ++k) {
      const unsigned char t = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((t & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (t & 0x3fu);
    }
    const unsigned least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < least[len] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp <= 0x9f)) return false;
    i += static_cast<std::size_t>(len);
  }
  return true;
}

std::string utf8_prefix(const std::string& s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return s;
  std::size_t n = max_bytes;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xc0) == 0x80) --n;  // s[n] continues a character
  return s.substr(0, n);
}

void check_folder_name(const CheckedTable& t, const std::string& key, const std::string& name) {
  const bool printable = printable_utf8(name);
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos || !printable ||
      name.size() > kFolderNameMaxBytes)
    t.fail(key, "'" + (printable ? utf8_prefix(name, 60) : std::string("(a name with control characters or invalid UTF-8)")) +
                    "' is not " + kFolderNameRule + " (it names the default results folder)");
}

}  // namespace crushlab
