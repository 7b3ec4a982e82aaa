#include "stride/firmware/yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace stride::firmware {

namespace yaml_detail {

struct DocState {
  YAML::Node root;
  std::string source;
  std::filesystem::path base_dir;
  std::map<std::string, int, std::less<>> consumed;  // path -> 1-based line of its key
  std::set<std::string, std::less<>> opaque;         // consumed with everything below
};

namespace {

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
  }
  return "?";
}

// yaml-cpp tags plain scalars "?" and quoted ones "!": a quoted "500" is text, not a number.
bool plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

template <class Int>
bool parse_integer(std::string_view text, Int& out) {
  bool negative = false;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  }
  if (text.empty()) return false;
  std::uint64_t magnitude = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), magnitude, base);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  if constexpr (std::is_signed_v<Int>) {
    constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    if (negative) {
      if (magnitude > kMax + 1) return false;
      out = magnitude == kMax + 1 ? std::numeric_limits<std::int64_t>::min()
                                  : -static_cast<std::int64_t>(magnitude);
    } else {
      if (magnitude > kMax) return false;
      out = static_cast<std::int64_t>(magnitude);
    }
  } else {
    if (negative && magnitude != 0) return false;
    out = magnitude;
  }
  return true;
}

}  // namespace

std::optional<std::string> parse(const YAML::Node& node, bool& out) {
  if (plain_scalar(node)) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") {
      out = true;
      return std::nullopt;
    }
    if (s == "false" || s == "False" || s == "FALSE") {
      out = false;
      return std::nullopt;
    }
  }
  return "expected true or false (got " + describe(node) + ")";
}

std::optional<std::string> parse(const YAML::Node& node, std::int64_t& out) {
  if (plain_scalar(node) && parse_integer(node.Scalar(), out)) return std::nullopt;
  return "expected an integer (got " + describe(node) + ")";
}

std::optional<std::string> parse(const YAML::Node& node, std::uint64_t& out) {
  if (plain_scalar(node)) {
    if (parse_integer(node.Scalar(), out)) return std::nullopt;
    std::int64_t negative = 0;
    if (parse_integer(node.Scalar(), negative) && negative < 0) {
      return "must be >= 0 (got " + node.Scalar() + ")";
    }
  }
  return "expected a non-negative integer (got " + describe(node) + ")";
}

std::optional<std::string> parse(const YAML::Node& node, double& out) {
  if (plain_scalar(node)) {
    std::string_view text = node.Scalar();
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    if (ec == std::errc() && end == text.data() + text.size() && !text.empty()) {
      if (!std::isfinite(out)) return "must be finite (got " + node.Scalar() + ")";
      return std::nullopt;
    }
    if (text == ".inf" || text == ".Inf" || text == "-.inf" || text == ".nan" || text == ".NaN") {
      return "must be finite (got " + node.Scalar() + ")";
    }
  }
  return "expected a number (got " + describe(node) + ")";
}

std::optional<std::string> parse(const YAML::Node& node, std::string& out) {
  if (node.IsScalar()) {
    out = node.Scalar();
    return std::nullopt;
  }
  return "expected a string (got " + describe(node) + ")";
}

std::string format_number(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}
std::string format_number(std::int64_t x) { return std::to_string(x); }
std::string format_number(std::uint64_t x) { return std::to_string(x); }

}  // namespace yaml_detail

using yaml_detail::DocState;

namespace {

std::string format_what(const std::string& source, const std::string& path, int line,
                        const std::string& message) {
  std::string out = source;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!path.empty()) out += path + ": ";
  return out + message;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::string path, int line, std::string message)
    : std::runtime_error(format_what(source, path, line, message)),
      source_(std::move(source)),
      path_(std::move(path)),
      line_(line),
      message_(std::move(message)) {}

// ----------------------------------------------------------------------------- YamlDocument

YamlDocument YamlDocument::from_string(std::string_view text, std::string source_name,
                                       std::filesystem::path base_dir) {
  auto state = std::make_shared<DocState>();
  state->source = std::move(source_name);
  state->base_dir = std::move(base_dir);
  // yaml-cpp stops a scalar at a NUL byte without a word: a name would silently lose its tail.
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const auto line =
        1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n');
    throw ConfigError(state->source, "", static_cast<int>(line), "contains a NUL byte");
  }
  try {
    std::vector<YAML::Node> docs = YAML::LoadAll(std::string(text));
    // A second document after `---` would be ignored: most likely two files pasted together.
    // (A trailing '---' with nothing, or only comments, after it is an empty document: harmless.)
    for (std::size_t i = 1; i < docs.size(); ++i) {
      if (docs[i].IsNull()) continue;
      throw ConfigError(state->source, "", docs[i].Mark().is_null() ? 0 : docs[i].Mark().line + 1,
                        "more than one YAML document (a second '---'): one config per file");
    }
    if (!docs.empty()) state->root = docs.front();
  } catch (const YAML::Exception& e) {
    throw ConfigError(state->source, "", e.mark.is_null() ? 0 : e.mark.line + 1,
                      "YAML syntax error: " + e.msg);
  }
  return YamlDocument(std::move(state));
}

YamlDocument YamlDocument::from_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw ConfigError(file.string(), "", 0, "is a directory, not a file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string(), "", 0, "cannot open file");
  // Bounded: a device such as /dev/zero, or a wrong file, must not be read until memory runs out.
  constexpr std::size_t kMaxBytes = 4u << 20;
  std::string text(kMaxBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxBytes) {
    throw ConfigError(file.string(), "", 0, "larger than 4 MiB: not a config or script");
  }
  std::filesystem::path dir = std::filesystem::absolute(file, ec).parent_path();
  if (ec) dir = file.parent_path();
  return from_string(text, file.string(), dir);
}

YamlReader YamlDocument::root() const {
  YamlReader r(state_, state_->root, "");
  if (!state_->root.IsMap()) {
    throw ConfigError(
        state_->source, "", 0,
        "the document must be a map of keys (got " + yaml_detail::describe(state_->root) + ")");
  }
  return r;
}

const std::string& YamlDocument::source() const { return state_->source; }
const std::filesystem::path& YamlDocument::base_dir() const { return state_->base_dir; }

ConfigError YamlDocument::error_at(std::string_view path, std::string message) const {
  const auto it = state_->consumed.find(path);
  return ConfigError(state_->source, std::string(path),
                     it == state_->consumed.end() ? 0 : it->second, std::move(message));
}

namespace {

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

void walk(const DocState& doc, const YAML::Node& node, const std::string& path) {
  if (doc.opaque.count(path) != 0) return;
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int line = it->first.Mark().line + 1;
      if (!it->first.IsScalar()) {
        throw ConfigError(doc.source, path, line, "keys must be plain names");
      }
      const std::string& key = it->first.Scalar();
      const std::string child = join(path, key);
      if (!seen.insert(key).second) throw ConfigError(doc.source, child, line, "duplicate key");
      if (doc.consumed.count(child) == 0) throw ConfigError(doc.source, child, line, "unknown key");
      walk(doc, it->second, child);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      walk(doc, node[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

}  // namespace

void YamlDocument::check_unknown_keys() const { walk(*state_, state_->root, ""); }

// ------------------------------------------------------------------------------- YamlReader

std::string YamlReader::child_path(std::string_view key) const { return join(path_, key); }

void YamlReader::fail(const std::string& path, int line, std::string message) const {
  if (line <= 0) {
    const auto it = doc_->consumed.find(path);
    if (it != doc_->consumed.end()) line = it->second;
  }
  throw ConfigError(doc_->source, path, line, std::move(message));
}

ConfigError YamlReader::error(std::string message) const {
  const auto it = doc_->consumed.find(path_);
  const int line = it != doc_->consumed.end() ? it->second : node_.Mark().line + 1;
  return ConfigError(doc_->source, path_, line, std::move(message));
}

ConfigError YamlReader::error(std::string_view key, std::string message) const {
  const std::string path = child_path(key);
  const auto it = doc_->consumed.find(path);
  const int line = it != doc_->consumed.end() ? it->second : node_.Mark().line + 1;
  return ConfigError(doc_->source, path, line, std::move(message));
}

void YamlReader::expect_map() const {
  if (!node_.IsMap()) {
    fail(path_, node_.Mark().line + 1, "expected a map (got " + yaml_detail::describe(node_) + ")");
  }
}

YAML::Node YamlReader::find(std::string_view key) const {
  expect_map();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      doc_->consumed.emplace(child_path(key), it->first.Mark().line + 1);
      return it->second;
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node YamlReader::require(std::string_view key) const {
  YAML::Node n = find(key);
  if (!n.IsDefined()) fail(child_path(key), node_.Mark().line + 1, "missing key");
  return n;
}

bool YamlReader::has(std::string_view key) const {
  expect_map();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return true;
  }
  return false;
}

std::filesystem::path YamlReader::get_path(std::string_view key) const {
  const std::filesystem::path p = get<std::string>(key);
  if (p.empty()) fail(child_path(key), 0, "must not be empty");
  return p.is_absolute() ? p : (doc_->base_dir / p).lexically_normal();
}

YamlReader YamlReader::map(std::string_view key) const {
  const YAML::Node n = require(key);
  if (!n.IsMap()) {
    fail(child_path(key), 0, "expected a map (got " + yaml_detail::describe(n) + ")");
  }
  return YamlReader(doc_, n, child_path(key));
}

std::optional<YamlReader> YamlReader::optional_map(std::string_view key) const {
  if (!find(key).IsDefined()) return std::nullopt;
  return map(key);
}

YamlReader YamlReader::seq(std::string_view key) const {
  const YAML::Node n = require(key);
  if (!n.IsSequence()) {
    fail(child_path(key), 0, "expected a sequence (got " + yaml_detail::describe(n) + ")");
  }
  return YamlReader(doc_, n, child_path(key));
}

std::optional<YamlReader> YamlReader::optional_seq(std::string_view key) const {
  if (!find(key).IsDefined()) return std::nullopt;
  return seq(key);
}

std::vector<std::string> YamlReader::keys() const {
  expect_map();
  std::vector<std::string> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) fail(path_, it->first.Mark().line + 1, "keys must be plain names");
    out.push_back(it->first.Scalar());
    doc_->consumed.emplace(child_path(out.back()), it->first.Mark().line + 1);
  }
  return out;
}

void YamlReader::skip(std::string_view key) const {
  if (find(key).IsDefined()) doc_->opaque.insert(child_path(key));
}

YamlReader YamlReader::at(std::size_t index) const {
  if (!node_.IsSequence()) {
    fail(path_, 0, "expected a sequence (got " + yaml_detail::describe(node_) + ")");
  }
  const std::string path = path_ + "[" + std::to_string(index) + "]";
  const YAML::Node n = node_[index];
  doc_->consumed.emplace(path, n.Mark().line + 1);
  return YamlReader(doc_, n, path);
}

}  // namespace stride::firmware
