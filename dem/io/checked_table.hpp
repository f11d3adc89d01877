// CheckedTable: typed, range-checked reading of one TOML table, in the spirit of deal.II's
// ParameterHandler. Every getter records the key as known; finish() rejects any key that was
// not asked for. Messages read "<file>:<line>: <key path>: <problem> (allowed: ...)".
// With a KeySchema (io/key_docs.hpp) every key read must be declared there (else
// std::logic_error: the reader and its documentation disagree) and is recorded as read.
#pragma once
#include <toml++/toml.h>

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.hpp"
#include "io/case_error.hpp"
#include "io/case_override.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  std::string describe() const;
  bool contains(double v) const;
};
// Helpers for common ranges.
inline Range positive() { return {0, 1e300, true, false}; }
inline Range non_negative() { return {0, 1e300, false, false}; }
inline Range closed(double a, double b) { return {a, b, false, false}; }
inline Range open(double a, double b) { return {a, b, true, true}; }
inline Range left_closed(double a, double b) { return {a, b, false, true}; }
inline Range right_closed(double a, double b) { return {a, b, true, false}; }

// The shortest decimal that reads back as v (1.0000001 stays 1.0000001, not "1"): for messages.
std::string exact_number(double v);
// Reads and parses a TOML case file; `text` receives its contents. Throws CaseError naming the
// file (and line) when it cannot be read (a folder, a device, no such file) or is not valid TOML.
// With overrides, each is applied to the table (its nodes carry the override as their source,
// so that the checked reader's type, range and unknown-key errors name it: "--set k=v: k: ..."),
// and `text` receives the case text as run: the file with each value replaced in place (or the
// key added under its table's header) and a first comment line listing the overrides; that text
// parses to the very table the reader reads (checked), and is what results and checkpoints record.
toml::table parse_case_file(const std::string& path, std::string* text = nullptr, const CaseOverrides& overrides = {});

class CheckedTable {
 public:
  CheckedTable(const toml::table& t, std::string file, std::string path, const KeySchema* schema = nullptr);

  bool has(const std::string& key) const;
  double number(const std::string& key, Range r, std::optional<double> def = std::nullopt);
  long integer(const std::string& key, long lo, long hi, std::optional<long> def = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> def = std::nullopt);
  std::string string(const std::string& key, std::optional<std::string> def = std::nullopt,
                     const std::vector<std::string>& allowed = {});
  Vec3 vec3(const std::string& key, std::optional<Vec3> def = std::nullopt);
  std::vector<double> numbers(const std::string& key, std::size_t count, Range r);
  // A non-empty array of any length (absent: empty); integers = true accepts only integers.
  std::vector<double> number_list(const std::string& key, Range r, bool integers = false);
  // `old` is a deprecated spelling of `key`: when only `old` is given, its value is read for
  // `key` with a warning on stderr; both given is an error.
  void deprecated_alias(const std::string& key, const std::string& old);
  // A sub-table or array of tables; empty when absent.
  std::optional<CheckedTable> table(const std::string& key);
  // The sub-table `key`; when absent, an empty stand-in from which every key reads its default
  // (or, with `missing` given, the failure "<file>: <missing>" for a required table).
  CheckedTable section(const std::string& key, const std::string& missing = "");
  std::vector<CheckedTable> array_of_tables(const std::string& key);
  const toml::node* raw(const std::string& key);  // marks the key as known

  // Rejects unknown keys.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // "" for the top level, "grain[2]", "compression"

 private:
  const toml::node* get(const std::string& key, bool required, bool is_table = false);
  const toml::node* lookup(const std::string& key) const;  // follows a deprecated alias
  std::string where(const toml::node* n) const;
  std::vector<double> elements(const std::string& key, const toml::node& n, Range r, bool integers,
                               const std::string& what) const;
  void declare(const std::string& key, bool is_table);

  const toml::table* table_;
  std::string file_, path_;
  const KeySchema* schema_;
  mutable std::set<std::string> known_;
  std::vector<std::pair<std::string, std::string>> aliases_;  // (key, deprecated spelling)
};

// A name that becomes a folder (results/<name>): one path component — not empty, not "." or "..",
// no '/', valid UTF-8 without a control character (C0, DEL, C1), at most kFolderNameMaxBytes bytes
// (the file system's 255 per name, less what crushlab appends: .checkpoint.partial-<pid> and the like).
// Fails naming the key otherwise.
inline constexpr std::size_t kFolderNameMaxBytes = 200;  // kFolderNameRule says it too (checked below)
// True if s is valid UTF-8 without C0, DEL or C1 control characters (a name that is printed).
bool printable_utf8(const std::string& s);
// The longest prefix of s of at most max_bytes that does not cut a UTF-8 character (for messages).
std::string utf8_prefix(const std::string& s, std::size_t max_bytes);
void check_folder_name(const CheckedTable& t, const std::string& key, const std::string& name);
inline constexpr const char* kFolderNameRule =
    "a folder name: not empty, not . or .., no '/', valid UTF-8 without control characters, <= 200 bytes";

// True if rule ends with "<= <n> bytes" (so that the documented rule cannot drift from the limit).
constexpr bool states_byte_limit(std::string_view rule, std::size_t n) {
  constexpr std::string_view tail = " bytes", head = "<= ";
  if (rule.size() < tail.size() || rule.substr(rule.size() - tail.size()) != tail) return false;
  rule.remove_suffix(tail.size());
  do {
    if (rule.empty() || rule.back() != static_cast<char>('0' + n % 10)) return false;
    rule.remove_suffix(1);
    n /= 10;
  } while (n > 0);
  return rule.size() >= head.size() && rule.substr(rule.size() - head.size()) == head;
}
static_assert(states_byte_limit(kFolderNameRule, kFolderNameMaxBytes), "kFolderNameRule must state kFolderNameMaxBytes");

}  // namespace crushlab
