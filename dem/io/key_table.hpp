// Key<T>: one typed declaration per case key — its path, type, default, allowed range and meaning
// (with the unit) — and how it is read into a field of T. From one list of them come
//   * the reader: read_keys() walks the keys of one table in declaration order and reads each with
//     CheckedTable's checks (the same type, range and unknown-key messages as a hand-written read);
//   * the key table (KeySchema, io/key_docs.hpp) that `crushlab keys` prints and the docs hold.
// A key whose reading depends on other keys (a file to load, a default computed from another key,
// a check across keys) is declared with documented(): its documentation lives in the list, its
// reading in the reader beside the check.
//   number("drop.gravity", &CrushTestSpec::gravity, positive(), "9.81", "g [m/s²], along −z")
// A default is written as text, as the docs show it ("16e-3", "1/6", "required"), and read as the
// number it spells. nest() places the keys of a shared group (a material, bond properties) in a
// member of the case. Keys are full dotted paths; an array of tables is "grain[]" ("grain[].path").
#pragma once
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "core/keyword.hpp"
#include "core/vec3.hpp"
#include "io/checked_table.hpp"
#include "io/key_docs.hpp"

namespace crushlab {

template <class T>
struct Key {
  KeyDoc doc;
  // Reads the key (by its last name) from the table of its section into T; empty: the reader's own code reads it.
  std::function<void(CheckedTable&, const std::string&, T&)> read;
};
template <class T>
using Keys = std::vector<Key<T>>;

// The default a declaration spells: "required" -> none; "9.81", "16e-3", "1/6" -> the number.
std::optional<double> number_default(const std::string& def);
std::optional<long> integer_default(const std::string& def);
// "[1, 1e9]", "[0, 2^62]", "[1, 100000]": an integer range as the docs write it.
std::string integer_range_text(long lo, long hi);
// "\"a\", \"b\"".
std::string quoted_words(const std::vector<std::string>& words);

template <class T>
Key<T> number(std::string path, double T::*m, Range r, std::string def, std::string meaning, std::string allowed = "") {
  const std::optional<double> d = number_default(def);
  return {{std::move(path), "number", def, allowed.empty() ? r.describe() : allowed, std::move(meaning)},
          [m, r, d](CheckedTable& t, const std::string& k, T& x) { x.*m = t.number(k, r, d); }};
}
// A number whose default is the value of another key of the same table, read before it.
template <class T>
Key<T> number_or(std::string path, double T::*m, Range r, double T::*default_from, std::string def_doc, std::string meaning,
                 std::string allowed = "") {
  return {{std::move(path), "number", std::move(def_doc), allowed.empty() ? r.describe() : allowed, std::move(meaning)},
          [m, r, default_from](CheckedTable& t, const std::string& k, T& x) { x.*m = t.number(k, r, x.*default_from); }};
}
template <class T, class M>
Key<T> integer(std::string path, M T::*m, long lo, long hi, std::string def, std::string meaning, std::string allowed = "") {
  const std::optional<long> d = integer_default(def);
  return {{std::move(path), "integer", def, allowed.empty() ? integer_range_text(lo, hi) : allowed, std::move(meaning)},
          [m, lo, hi, d](CheckedTable& t, const std::string& k, T& x) { x.*m = static_cast<M>(t.integer(k, lo, hi, d)); }};
}
template <class T>
Key<T> flag(std::string path, bool T::*m, std::string def, std::string meaning, std::string allowed = "") {
  std::optional<bool> d;
  if (def != "required") d = def == "true";
  return {{std::move(path), "bool", def, std::move(allowed), std::move(meaning)},
          [m, d](CheckedTable& t, const std::string& k, T& x) { x.*m = t.boolean(k, d); }};
}
// A keyword that selects an enum value (`def`: a keyword or "required").
template <class T, class E>
Key<T> choice(std::string path, E T::*m, const Keywords<E>& kw, std::string def, std::string meaning) {
  const std::optional<std::string> d = def == "required" ? std::nullopt : std::optional<std::string>(def);
  const std::vector<std::string> allowed = words(kw);
  return {{std::move(path), "string", d ? "\"" + def + "\"" : def, quoted_words(allowed), std::move(meaning)},
          [m, &kw, d, allowed](CheckedTable& t, const std::string& k, T& x) { x.*m = value_of(kw, t.string(k, d, allowed)); }};
}
// A string out of a list, kept as the string.
template <class T>
Key<T> one_of(std::string path, std::string T::*m, std::vector<std::string> allowed, std::string def, std::string meaning) {
  return {{std::move(path), "string", "\"" + def + "\"", quoted_words(allowed), std::move(meaning)},
          [m, allowed, def](CheckedTable& t, const std::string& k, T& x) { x.*m = t.string(k, def, allowed); }};
}
template <class T>
Key<T> vector3(std::string path, Vec3 T::*m, std::optional<Vec3> def, std::string def_doc, std::string meaning) {
  return {{std::move(path), "[3 numbers]", std::move(def_doc), "finite", std::move(meaning)},
          [m, def](CheckedTable& t, const std::string& k, T& x) { x.*m = t.vec3(k, def); }};
}
// A key read with its own rule (given here) or by the reader's code (no rule).
template <class T>
Key<T> documented(KeyDoc doc, std::function<void(CheckedTable&, const std::string&, T&)> read = nullptr) {
  return {std::move(doc), std::move(read)};
}

// The keys of a group read into the member `sub` of T.
template <class T, class M>
Keys<T> nest(M T::*sub, const Keys<M>& keys) {
  Keys<T> out;
  for (const Key<M>& k : keys) {
    std::function<void(CheckedTable&, const std::string&, T&)> read;
    if (k.read) read = [r = k.read, sub](CheckedTable& t, const std::string& n, T& x) { r(t, n, x.*sub); };
    out.push_back({k.doc, read});
  }
  return out;
}
template <class T>
Keys<T> concat(std::initializer_list<Keys<T>> parts) {
  Keys<T> out;
  for (const Keys<T>& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
template <class T>
std::vector<KeyDoc> docs(const Keys<T>& keys) {
  std::vector<KeyDoc> out;
  for (const Key<T>& k : keys) out.push_back(k.doc);
  return out;
}

// The key table (`crushlab keys`, the docs, the reader's unknown-key check) of the case type T whose
// keys are all in `keys`, made on the first call: a protocol's <kind>_case_keys() is this call.
// One table per type: `kind` and `keys` must be the same at every call for a given T.
template <class T>
const KeySchema& case_schema(const std::string& kind, const Keys<T>& keys) {
  static const KeySchema schema(kind, docs(keys));
  return schema;
}

// Reads every declared key of `t`'s section ("grain[2]" is section "grain[]") into x, in declaration order.
template <class T>
void read_keys(CheckedTable& t, const Keys<T>& keys, T& x) {
  const std::string section = KeySchema::normalize(t.path());
  for (const Key<T>& k : keys)
    if (k.read && KeySchema::section_of(k.doc.key) == section) {
      const std::size_t dot = k.doc.key.rfind('.');
      k.read(t, dot == std::string::npos ? k.doc.key : k.doc.key.substr(dot + 1), x);
    }
}

// read_keys() on the sub-table `key` of `top` (an empty one when absent, so that every key takes its
// default; with `missing` given the table is required and its absence that failure), then finish().
template <class T>
void read_table(CheckedTable& top, const std::string& key, const Keys<T>& keys, T& x, const std::string& missing = "") {
  CheckedTable t = top.section(key, missing);
  read_keys(t, keys, x);
  t.finish();
}

// A case file opened for its reader: the table as read (overrides applied, c.text the case text as
// run, c.file its path) and its checked top level, whose own keys (`name`, ...) are read into c.
template <class T>
class CaseFile {
  toml::table root_;

 public:
  CheckedTable top;
  CaseFile(T& c, const std::string& path, const KeySchema& schema, const Keys<T>& keys, const CaseOverrides& overrides)
      : root_(parse_case_file(path, &c.text, overrides)), top(root_, path, "", &schema) {
    c.file = path;
    read_keys(top, keys, c);
  }
  CaseFile(const CaseFile&) = delete;
  CaseFile& operator=(const CaseFile&) = delete;
};

}  // namespace crushlab
