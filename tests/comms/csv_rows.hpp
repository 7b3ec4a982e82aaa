// A stride-record (or ground-truth) CSV as rows keyed by the header's column names, for the comms
// tests that judge recordings. Quoted fields may hold commas.
#pragma once

#include <cstddef>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace stride::comms::test {

using CsvRow = std::map<std::string, std::string>;

inline std::vector<std::string> split_csv_line(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : s) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

inline std::vector<CsvRow> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::vector<CsvRow> rows;
  std::string line;
  if (!std::getline(f, line)) return rows;
  const std::vector<std::string> header = split_csv_line(line);
  while (std::getline(f, line)) {
    const std::vector<std::string> v = split_csv_line(line);
    CsvRow row;
    for (std::size_t i = 0; i < header.size() && i < v.size(); ++i) row[header[i]] = v[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace stride::comms::test
