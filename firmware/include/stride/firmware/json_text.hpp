// A minimal streaming JSON writer for the firmware's run report (the firmware must not depend on
// sim_hal, whose writer serves the simulator's report). Not real-time: used once, at exit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stride::firmware {

class JsonText {
 public:
  JsonText& begin_object(std::string_view key = {});
  JsonText& end_object();
  JsonText& begin_array(std::string_view key = {});
  JsonText& end_array();
  // Inside an object pass a key; inside an array leave it empty.
  JsonText& value(std::string_view key, std::string_view s);
  JsonText& value(std::string_view key, const char* s) { return value(key, std::string_view(s)); }
  JsonText& value(std::string_view key, double x);  // non-finite: null
  JsonText& value(std::string_view key, std::int64_t x);
  JsonText& value(std::string_view key, std::uint64_t x);
  JsonText& value(std::string_view key, int x) { return value(key, static_cast<std::int64_t>(x)); }
  JsonText& value(std::string_view key, bool b);
  JsonText& null(std::string_view key);
  template <class T>
  JsonText& optional(std::string_view key, const std::optional<T>& v) {
    return v ? value(key, *v) : null(key);
  }

  const std::string& str() const { return out_; }

 private:
  void prefix(std::string_view key);
  void string(std::string_view s);
  std::string out_;
  std::vector<bool> first_{true};  // per nesting level: no comma needed yet
};

}  // namespace stride::firmware
