#include "stride/firmware/json_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace stride::firmware {

void JsonText::prefix(std::string_view key) {
  if (!first_.back()) out_ += ",";
  first_.back() = false;
  out_ += "\n";
  out_.append(2 * (first_.size() - 1), ' ');
  if (!key.empty()) {
    string(key);
    out_ += ": ";
  }
}

void JsonText::string(std::string_view s) {
  out_ += '"';
  for (const char c : s) {
    switch (c) {
      case '"':
        out_ += "\\\"";
        break;
      case '\\':
        out_ += "\\\\";
        break;
      case '\n':
        out_ += "\\n";
        break;
      case '\t':
        out_ += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out_ += buf;
        } else {
          out_ += c;
        }
    }
  }
  out_ += '"';
}

JsonText& JsonText::begin_object(std::string_view key) {
  if (first_.size() > 1 || !out_.empty()) prefix(key);
  out_ += "{";
  first_.push_back(true);
  return *this;
}

JsonText& JsonText::end_object() {
  first_.pop_back();
  out_ += "\n";
  out_.append(2 * (first_.size() - 1), ' ');
  out_ += "}";
  return *this;
}

JsonText& JsonText::begin_array(std::string_view key) {
  prefix(key);
  out_ += "[";
  first_.push_back(true);
  return *this;
}

JsonText& JsonText::end_array() {
  end_object();
  out_.back() = ']';
  return *this;
}

JsonText& JsonText::value(std::string_view key, std::string_view s) {
  prefix(key);
  string(s);
  return *this;
}

JsonText& JsonText::value(std::string_view key, double x) {
  prefix(key);
  if (!std::isfinite(x)) {
    out_ += "null";
  } else {
    // The shortest text that reads back as the same double: a fixed number of significant digits
    // either rounds away what a wall-clock stamp (1.8e9 s) carries below ten seconds or prints
    // 0.1 as 0.10000000000000001.
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    out_.append(buf, r.ptr);
  }
  return *this;
}

JsonText& JsonText::value(std::string_view key, std::int64_t x) {
  prefix(key);
  out_ += std::to_string(x);
  return *this;
}

JsonText& JsonText::value(std::string_view key, std::uint64_t x) {
  prefix(key);
  out_ += std::to_string(x);
  return *this;
}

JsonText& JsonText::value(std::string_view key, bool b) {
  prefix(key);
  out_ += b ? "true" : "false";
  return *this;
}

JsonText& JsonText::null(std::string_view key) {
  prefix(key);
  out_ += "null";
  return *this;
}

}  // namespace stride::firmware
