#include "io/json_reader.hpp"

#include "io/results_folder.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/case_error.hpp"

namespace crushlab {

namespace {

struct Parser {
  const std::string& s;
  const std::string& source;
  std::size_t i = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw CaseError(source + ": not valid JSON at byte " + std::to_string(i) + ": " + what);
  }
  void space() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\n' || s[i] == '\r' || s[i] == '\t')) ++i;
  }
  bool take(const char* word) {
    const std::size_t n = std::char_traits<char>::length(word);
    if (s.compare(i, n, word) != 0) return false;
    i += n;
    return true;
  }
  std::string text() {
    if (s[i] != '"') fail("a string expected");
    ++i;
    std::string out;
    while (true) {
      if (i >= s.size()) fail("unterminated string");
      const char c = s[i++];
      if (c == '"') return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i >= s.size()) fail("unterminated escape");
      const char e = s[i++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {  // kept as UTF-8 for the basic plane
          if (i + 4 > s.size()) fail("short \\u escape");
          const unsigned long cp = std::strtoul(s.substr(i, 4).c_str(), nullptr, 16);
          i += 4;
          if (cp < 0x80) out += char(cp);
          else if (cp < 0x800) out += char(0xC0 | (cp >> 6)), out += char(0x80 | (cp & 0x3F));
          else out += char(0xE0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
          break;
        }
        default: fail("unknown escape");
      }
    }
  }
  // The elements of an object or an array from its opening bracket (at i) to `close`, each read by `element`.
  template <class F>
  void elements(char close, F element) {
    ++i;
    space();
    if (i < s.size() && s[i] == close) {
      ++i;
      return;
    }
    while (true) {
      element();
      space();
      if (i < s.size() && s[i] == ',') { ++i; continue; }
      if (i < s.size() && s[i] == close) { ++i; return; }
      fail(std::string("',' or '") + close + "' expected");
    }
  }
  JsonValue value(const std::string& where) {
    space();
    if (i >= s.size()) fail("a value expected");
    JsonValue v;
    v.where = where;
    const char c = s[i];
    if (c == '{') {
      v.kind = JsonValue::Kind::kObject;
      elements('}', [&] {
        space();
        const std::string key = text();
        space();
        if (i >= s.size() || s[i] != ':') fail("':' expected");
        ++i;
        v.object[key] = value(where + "." + key);
      });
      return v;
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::kArray;
      elements(']', [&] { v.array.push_back(value(where + "[" + std::to_string(v.array.size()) + "]")); });
      return v;
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::kString;
      v.string = text();
      return v;
    }
    if (take("true")) return v.kind = JsonValue::Kind::kBool, v.boolean = true, v;
    if (take("false")) return v.kind = JsonValue::Kind::kBool, v;
    if (take("null")) return v;
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    v.number = std::strtod(begin, &end);
    if (end == begin) fail("a value expected");
    i += static_cast<std::size_t>(end - begin);
    v.kind = JsonValue::Kind::kNumber;
    return v;
  }
};

}  // namespace

const JsonValue& JsonValue::operator[](const std::string& key) const {
  if (kind != Kind::kObject) throw CaseError(where + ": an object expected");
  const auto it = object.find(key);
  if (it == object.end()) throw CaseError(where + ": no member '" + key + "'");
  return it->second;
}

const JsonValue& JsonValue::at(std::size_t k) const {
  if (kind != Kind::kArray || k >= array.size()) throw CaseError(where + ": no element " + std::to_string(k));
  return array[k];
}

double JsonValue::num() const {
  if (kind == Kind::kNull) return NAN;
  if (kind != Kind::kNumber) throw CaseError(where + ": a number expected");
  return number;
}

const std::string& JsonValue::str() const {
  if (kind != Kind::kString) throw CaseError(where + ": a string expected");
  return string;
}

std::vector<double> JsonValue::numbers() const {
  if (kind != Kind::kArray) throw CaseError(where + ": an array of numbers expected");
  std::vector<double> v;
  for (const JsonValue& e : array) v.push_back(e.num());
  return v;
}

JsonValue parse_json(const std::string& text, const std::string& source) {
  Parser p{text, source};
  JsonValue v = p.value(source);
  p.space();
  if (p.i != text.size()) p.fail("text after the value");
  return v;
}

JsonValue read_json_file(const std::string& path) {
  refuse_non_regular_input(path, "a JSON file");
  note_input_file(path);
  std::ifstream in(path);
  if (!in) throw CaseError(path + ": cannot be read");
  std::ostringstream o;
  o << in.rdbuf();
  return parse_json(o.str(), path);
}

}  // namespace crushlab
