// JsonWriter: a tiny streaming JSON writer for the machine-readable run summaries.
#pragma once
#include <sstream>
#include <string>
#include <vector>

namespace crushlab {

class JsonWriter {
 public:
  JsonWriter& begin_object(const std::string& key = "");
  JsonWriter& end_object();
  JsonWriter& begin_array(const std::string& key = "");
  JsonWriter& end_array();
  JsonWriter& value(const std::string& key, double v);
  JsonWriter& value(const std::string& key, long v);
  JsonWriter& value(const std::string& key, int v) { return value(key, static_cast<long>(v)); }
  JsonWriter& value(const std::string& key, unsigned v) { return value(key, static_cast<long>(v)); }
  JsonWriter& value(const std::string& key, unsigned long v) { return value(key, static_cast<long>(v)); }
  JsonWriter& value(const std::string& key, bool v);
  JsonWriter& value(const std::string& key, const std::string& v);
  JsonWriter& value(const std::string& key, const char* v) { return value(key, std::string(v)); }
  JsonWriter& value(const std::string& key, const std::vector<double>& v);
  JsonWriter& value(const std::string& key, const std::vector<std::string>& v);
  std::string str() const { return out_.str() + "\n"; }

  static std::string escape(const std::string& s);

 private:
  void key(const std::string& k);
  JsonWriter& open(const std::string& k, char bracket);
  JsonWriter& close(char bracket);
  std::ostringstream out_;
  std::vector<bool> first_;  // per open container: no element written yet
};

}  // namespace crushlab
