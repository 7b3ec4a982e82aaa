// Small helpers over firmware::YamlReader shared by the sim.yaml and scenario parsers.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "stride/firmware/yaml_reader.hpp"

namespace stride::sim::yaml_util {

using firmware::Bounds;
using firmware::YamlReader;

// A fixed-size list of numbers, e.g. `force_N: [0, 50, 0]`.
template <std::size_t N>
std::array<double, N> get_array(const YamlReader& r, std::string_view key,
                                std::optional<Bounds<double>> each = std::nullopt) {
  const YamlReader s = r.seq(key);
  if (s.size() != N) {
    throw r.error(
        key, "expected " + std::to_string(N) + " numbers (got " + std::to_string(s.size()) + ")");
  }
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = s.at(i).value<double>();
    if (each) {
      const auto& b = *each;
      const bool low = b.min && (b.min_exclusive ? !(out[i] > *b.min) : !(out[i] >= *b.min));
      const bool high = b.max && (b.max_exclusive ? !(out[i] < *b.max) : !(out[i] <= *b.max));
      if (low || high) throw s.at(i).error("out of range");
    }
  }
  return out;
}

template <std::size_t N>
std::array<double, N> get_array_or(const YamlReader& r, std::string_view key,
                                   const std::array<double, N>& fallback,
                                   std::optional<Bounds<double>> each = std::nullopt) {
  return r.has(key) ? get_array<N>(r, key, each) : fallback;
}

}  // namespace stride::sim::yaml_util
