#include "io/json_writer.hpp"

#include <cmath>
#include <cstdio>

namespace crushlab {

std::string JsonWriter::escape(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (c == '\n') {
      o += "\\n";
    } else if (c == '\t') {
      o += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

void JsonWriter::key(const std::string& k) {
  if (!first_.empty()) {
    if (!first_.back()) out_ << ",";
    first_.back() = false;
    out_ << "\n" << std::string(2 * first_.size(), ' ');
  }
  if (!k.empty()) out_ << escape(k) << ": ";
}

JsonWriter& JsonWriter::open(const std::string& k, char bracket) {
  key(k);
  out_ << bracket;
  first_.push_back(true);
  return *this;
}
JsonWriter& JsonWriter::close(char bracket) {
  first_.pop_back();
  out_ << "\n" << std::string(2 * first_.size(), ' ') << bracket;
  return *this;
}
JsonWriter& JsonWriter::begin_object(const std::string& k) { return open(k, '{'); }
JsonWriter& JsonWriter::end_object() { return close('}'); }
JsonWriter& JsonWriter::begin_array(const std::string& k) { return open(k, '['); }
JsonWriter& JsonWriter::end_array() { return close(']'); }
JsonWriter& JsonWriter::value(const std::string& k, const std::vector<std::string>& v) {
  begin_array(k);
  for (const std::string& s : v) value("", s);
  return end_array();
}
JsonWriter& JsonWriter::value(const std::string& k, double v) {
  key(k);
  if (std::isfinite(v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    out_ << buf;
  } else {
    out_ << "null";
  }
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& k, long v) {
  key(k);
  out_ << v;
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& k, bool v) {
  key(k);
  out_ << (v ? "true" : "false");
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& k, const std::string& v) {
  key(k);
  out_ << escape(v);
  return *this;
}
JsonWriter& JsonWriter::value(const std::string& k, const std::vector<double>& v) {
  key(k);
  out_ << "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.10g", i ? ", " : "", v[i]);
    out_ << buf;
  }
  out_ << "]";
  return *this;
}

}  // namespace crushlab
