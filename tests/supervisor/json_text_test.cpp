// The firmware's JSON reports: numbers read back as the doubles that were written (hil_check.py
// compares wall-clock stamps of 1.8e9 s at millisecond resolution).
#include "stride/firmware/json_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace stride::firmware {
namespace {

double read_back(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << json;
  return std::stod(json.substr(at + key.size() + 4));
}

TEST(JsonText, NumbersRoundTripExactly) {
  JsonText j;
  j.begin_object();
  j.value("stamp", 1797445678.2486111);
  j.value("tenth", 0.1);
  j.value("tiny", 3.0e-12);
  j.value("nan", std::numeric_limits<double>::quiet_NaN());
  j.end_object();
  const std::string& s = j.str();
  EXPECT_EQ(read_back(s, "stamp"), 1797445678.2486111);
  EXPECT_EQ(read_back(s, "tenth"), 0.1);
  EXPECT_NE(s.find("\"tenth\": 0.1,"), std::string::npos) << s;  // not 0.10000000000000001
  EXPECT_EQ(read_back(s, "tiny"), 3.0e-12);
  EXPECT_NE(s.find("\"nan\": null"), std::string::npos) << s;
}

}  // namespace
}  // namespace stride::firmware
