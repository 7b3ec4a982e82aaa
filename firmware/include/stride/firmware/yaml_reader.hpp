// A strict, path-tracking reader over yaml-cpp for every configuration file of the project (robot
// config, simulator scenarios, ...). What it adds to yaml-cpp:
//  - every error names the key's full path and line: "robot.yaml:42: joints[3].ranges.kp_max: must
//    be > kp_min (got 0)", as a ConfigError;
//  - strict scalars: numbers must be plain (a quoted "500" is a string, not a number), integers are
//    decimal or 0x-hex (yaml-cpp would read "010" as octal 8), floating-point values must be
//    finite, integers must fit the requested type, booleans are true/false only;
//  - unknown keys: the document remembers every key a reader consumed; check_unknown_keys() then
//    reports the first key nobody asked for (a typo such as `kp_mx` must not silently fall back
//    to a default), and duplicate keys (which yaml-cpp accepts silently).
//
// Usage:
//   YamlDocument doc = YamlDocument::from_file(path);
//   YamlReader root = doc.root();
//   double rate = root.get<double>("loop_rate_hz", greater_than(0.0));
//   YamlReader joints = root.seq("joints");
//   for (std::size_t i = 0; i < joints.size(); ++i) parse_joint(joints.at(i));
//   doc.check_unknown_keys();
//
// Not real-time: configuration is read once at start-up.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace stride::firmware {

class ConfigError : public std::runtime_error {
 public:
  // `line` is 1-based, 0 when unknown. `path` is "" for errors about the file as a whole.
  ConfigError(std::string source, std::string path, int line, std::string message);

  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  std::string source_, path_;
  int line_;
  std::string message_;
};

// Optional bounds for a numeric value. Build them with the helpers below.
template <class T>
struct Bounds {
  std::optional<T> min, max;
  bool min_exclusive = false;
  bool max_exclusive = false;

  bool contains(T v) const {
    const bool low = min && (min_exclusive ? !(v > *min) : !(v >= *min));
    const bool high = max && (max_exclusive ? !(v < *max) : !(v <= *max));
    return !low && !high;
  }
};
template <class T>
Bounds<T> at_least(T lo) {
  return {lo, std::nullopt, false, false};
}
template <class T>
Bounds<T> greater_than(T lo) {
  return {lo, std::nullopt, true, false};
}
template <class T>
Bounds<T> at_most(T hi) {
  return {std::nullopt, hi, false, false};
}
template <class T>
Bounds<T> in_range(T lo, T hi) {  // closed interval [lo, hi]
  return {lo, hi, false, false};
}
template <class T>
Bounds<T> above_up_to(T lo, T hi) {  // (lo, hi]
  return {lo, hi, true, false};
}

namespace yaml_detail {
struct DocState;
// Scalar conversions; return an error text ("expected a number (got 'x')") or nullopt on success.
std::optional<std::string> parse(const YAML::Node& node, bool& out);
std::optional<std::string> parse(const YAML::Node& node, std::int64_t& out);
std::optional<std::string> parse(const YAML::Node& node, std::uint64_t& out);
std::optional<std::string> parse(const YAML::Node& node, double& out);
std::optional<std::string> parse(const YAML::Node& node, std::string& out);
std::string format_number(double x);
std::string format_number(std::int64_t x);
std::string format_number(std::uint64_t x);
}  // namespace yaml_detail

class YamlReader;

class YamlDocument {
 public:
  // Throws ConfigError when the file cannot be read or is not valid YAML.
  static YamlDocument from_file(const std::filesystem::path& file);
  // `source_name` appears in messages; `base_dir` resolves relative paths (YamlReader::get_path).
  static YamlDocument from_string(std::string_view text, std::string source_name = "<string>",
                                  std::filesystem::path base_dir = {});

  // The top-level node; a ConfigError unless it is a map.
  YamlReader root() const;

  // Throws a ConfigError for the first map key (in document order) that no reader consumed, or
  // that appears twice in its map.
  void check_unknown_keys() const;

  // An error at `path` carrying that key's line when some reader has visited it.
  ConfigError error_at(std::string_view path, std::string message) const;

  const std::string& source() const;
  const std::filesystem::path& base_dir() const;

 private:
  explicit YamlDocument(std::shared_ptr<yaml_detail::DocState> state) : state_(std::move(state)) {}
  std::shared_ptr<yaml_detail::DocState> state_;
};

// A view on one node of a document, with its path. Cheap to copy.
class YamlReader {
 public:
  const std::string& path() const { return path_; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  int line() const { return node_.Mark().line + 1; }

  // --- maps ---
  bool has(std::string_view key) const;
  // Required scalar. T: bool, any integer type, double/float, std::string.
  template <class T>
  T get(std::string_view key) const;
  template <class T>
  T get(std::string_view key, const Bounds<T>& bounds) const;
  template <class T>
  T get_or(std::string_view key, T fallback) const;
  template <class T>
  T get_or(std::string_view key, T fallback, const Bounds<T>& bounds) const;
  // A path resolved against the document's directory (absolute paths stay as they are).
  std::filesystem::path get_path(std::string_view key) const;
  YamlReader map(std::string_view key) const;  // required; must be a map
  std::optional<YamlReader> optional_map(std::string_view key) const;
  YamlReader seq(std::string_view key) const;  // required; must be a sequence
  std::optional<YamlReader> optional_seq(std::string_view key) const;
  // The keys of this map in document order, all marked consumed (for maps keyed by name).
  std::vector<std::string> keys() const;
  // Marks `key` and everything below it consumed without reading it (a section another module
  // parses, or one that is deliberately ignored).
  void skip(std::string_view key) const;

  // --- sequences ---
  std::size_t size() const { return node_.size(); }
  YamlReader at(std::size_t index) const;

  // --- this node as a scalar (sequence elements) ---
  template <class T>
  T value() const;

  // Errors at this node or at one of its keys; throw the result.
  ConfigError error(std::string message) const;
  ConfigError error(std::string_view key, std::string message) const;
  std::string child_path(std::string_view key) const;

 private:
  friend class YamlDocument;
  YamlReader(std::shared_ptr<yaml_detail::DocState> doc, const YAML::Node& node, std::string path)
      : doc_(std::move(doc)), node_(node), path_(std::move(path)) {}

  // The value of `key` (marked consumed) or an undefined node when absent.
  YAML::Node find(std::string_view key) const;
  YAML::Node require(std::string_view key) const;  // throws "missing key"
  void expect_map() const;
  template <class T>
  T convert(const YAML::Node& node, const std::string& path) const;
  template <class T>
  void check_bounds(T v, const Bounds<T>& b, const std::string& path, int line) const;
  [[noreturn]] void fail(const std::string& path, int line, std::string message) const;

  std::shared_ptr<yaml_detail::DocState> doc_;
  YAML::Node node_;
  std::string path_;
};

// ---------------------------------------------------------------------------------------------
// Template definitions.

template <class T>
T YamlReader::convert(const YAML::Node& node, const std::string& path) const {
  const int line = node.Mark().line + 1;
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
    T out{};
    if (auto err = yaml_detail::parse(node, out)) fail(path, line, *err);
    return out;
  } else if constexpr (std::is_floating_point_v<T>) {
    double out = 0.0;
    if (auto err = yaml_detail::parse(node, out)) fail(path, line, *err);
    if (out < static_cast<double>(std::numeric_limits<T>::lowest()) ||
        out > static_cast<double>(std::numeric_limits<T>::max())) {
      fail(path, line, "out of range (got " + yaml_detail::format_number(out) + ")");
    }
    return static_cast<T>(out);
  } else if constexpr (std::is_integral_v<T>) {
    using Wide = std::conditional_t<std::is_signed_v<T>, std::int64_t, std::uint64_t>;
    Wide out = 0;
    if (auto err = yaml_detail::parse(node, out)) fail(path, line, *err);
    bool fits = out <= static_cast<Wide>(std::numeric_limits<T>::max());
    if constexpr (std::is_signed_v<T>)
      fits = fits && out >= static_cast<Wide>(std::numeric_limits<T>::min());
    if (!fits) {
      fail(path, line,
           "must be in [" +
               yaml_detail::format_number(static_cast<Wide>(std::numeric_limits<T>::min())) + ", " +
               yaml_detail::format_number(static_cast<Wide>(std::numeric_limits<T>::max())) +
               "] (got " + yaml_detail::format_number(out) + ")");
    }
    return static_cast<T>(out);
  } else {
    static_assert(sizeof(T) == 0, "YamlReader: unsupported value type");
  }
}

template <class T>
void YamlReader::check_bounds(T v, const Bounds<T>& b, const std::string& path, int line) const {
  auto fmt = [](T x) {
    if constexpr (std::is_floating_point_v<T>) {
      return yaml_detail::format_number(static_cast<double>(x));
    } else if constexpr (std::is_signed_v<T>) {
      return yaml_detail::format_number(static_cast<std::int64_t>(x));
    } else {
      return yaml_detail::format_number(static_cast<std::uint64_t>(x));
    }
  };
  if (b.contains(v)) return;
  std::string want;
  if (b.min && b.max) {
    want = std::string("must be in ") + (b.min_exclusive ? "(" : "[") + fmt(*b.min) + ", " +
           fmt(*b.max) + (b.max_exclusive ? ")" : "]");
  } else if (b.min) {
    want = std::string("must be ") + (b.min_exclusive ? "> " : ">= ") + fmt(*b.min);
  } else {
    want = std::string("must be ") + (b.max_exclusive ? "< " : "<= ") + fmt(*b.max);
  }
  fail(path, line, want + " (got " + fmt(v) + ")");
}

template <class T>
T YamlReader::get(std::string_view key) const {
  return convert<T>(require(key), child_path(key));
}

template <class T>
T YamlReader::get(std::string_view key, const Bounds<T>& bounds) const {
  const YAML::Node n = require(key);
  const T v = convert<T>(n, child_path(key));
  check_bounds(v, bounds, child_path(key), n.Mark().line + 1);
  return v;
}

template <class T>
T YamlReader::get_or(std::string_view key, T fallback) const {
  const YAML::Node n = find(key);
  return n.IsDefined() ? convert<T>(n, child_path(key)) : fallback;
}

template <class T>
T YamlReader::get_or(std::string_view key, T fallback, const Bounds<T>& bounds) const {
  const YAML::Node n = find(key);
  if (!n.IsDefined()) return fallback;
  const T v = convert<T>(n, child_path(key));
  check_bounds(v, bounds, child_path(key), n.Mark().line + 1);
  return v;
}

template <class T>
T YamlReader::value() const {
  return convert<T>(node_, path_);
}

}  // namespace stride::firmware
