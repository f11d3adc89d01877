// A small strict JSON reader (RFC 8259 values: objects, arrays, numbers, strings, true, false,
// null) for the summaries our own commands write (crushlab-fem, crushlab calibrate, crush), so
// that one command can read another's results. Errors are CaseError naming the source and the
// byte offset, or the missing key.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace crushlab {

class JsonValue {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> array;
  std::map<std::string, JsonValue> object;
  std::string where;  // source and path, for messages ("fem/summary.json: runs[0].centre")

  bool has(const std::string& key) const { return kind == Kind::kObject && object.count(key); }
  // Member / element / value of the expected kind, else CaseError naming `where`.
  const JsonValue& operator[](const std::string& key) const;
  const JsonValue& at(std::size_t i) const;
  double num() const;
  const std::string& str() const;
  std::vector<double> numbers() const;  // an array of numbers
};

JsonValue parse_json(const std::string& text, const std::string& source);
JsonValue read_json_file(const std::string& path);

}  // namespace crushlab
