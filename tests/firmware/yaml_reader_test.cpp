// The strict YAML reader every config uses.
#include "stride/firmware/yaml_reader.hpp"

#include <gtest/gtest.h>

namespace stride::firmware {
namespace {

// Runs `body` and returns the ConfigError's what() ("" when nothing was thrown).
template <class F>
std::string error_of(F&& body) {
  try {
    body();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlReader, ReadsTypedValues) {
  const YamlDocument doc = YamlDocument::from_string(
      "a: 1.5\nb: -3\nc: 0x7FF\nd: true\ne: hello\nf: 010\ng: +2\nlist: [1, 2, 3]\n"
      "m: {x: 1}\n",
      "t.yaml");
  const YamlReader r = doc.root();
  EXPECT_DOUBLE_EQ(r.get<double>("a"), 1.5);
  EXPECT_EQ(r.get<int>("b"), -3);
  EXPECT_EQ(r.get<std::uint32_t>("c"), 0x7FFu);
  EXPECT_TRUE(r.get<bool>("d"));
  EXPECT_EQ(r.get<std::string>("e"), "hello");
  EXPECT_EQ(r.get<int>("f"), 10);  // decimal, not octal
  EXPECT_DOUBLE_EQ(r.get<double>("g"), 2.0);
  const YamlReader list = r.seq("list");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list.at(2).value<int>(), 3);
  EXPECT_EQ(list.at(2).path(), "list[2]");
  EXPECT_EQ(r.map("m").get<int>("x"), 1);
  EXPECT_EQ(r.get_or<int>("absent", 7), 7);
  EXPECT_FALSE(r.has("absent"));
  EXPECT_NO_THROW(doc.check_unknown_keys());
}

TEST(YamlReader, StrictScalars) {
  const YamlDocument doc = YamlDocument::from_string(
      "quoted: \"500\"\ninf: .inf\nnan: .nan\nfrac: 1.5\nbig: 300\nneg: -1\nyes: yes\n"
      "nothing:\nseq: [1]\n",
      "t.yaml");
  const YamlReader r = doc.root();
  EXPECT_NE(
      error_of([&] { r.get<double>("quoted"); }).find("quoted: expected a number (got '500')"),
      std::string::npos);
  EXPECT_NE(error_of([&] { r.get<double>("inf"); }).find("inf: must be finite"), std::string::npos);
  EXPECT_NE(error_of([&] { r.get<double>("nan"); }).find("must be finite"), std::string::npos);
  EXPECT_NE(error_of([&] { r.get<int>("frac"); }).find("frac: expected an integer (got '1.5')"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { r.get<std::uint8_t>("big"); }).find("big: must be in [0, 255] (got 300)"),
      std::string::npos);
  EXPECT_NE(error_of([&] { r.get<unsigned>("neg"); }).find("neg: must be >= 0 (got -1)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.get<bool>("yes"); }).find("yes: expected true or false (got 'yes')"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.get<double>("nothing"); }).find("expected a number (got nothing)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.get<std::string>("seq"); }).find("expected a string (got a sequence)"),
            std::string::npos);
  EXPECT_EQ(r.get<std::string>("quoted"), "500");
}

TEST(YamlReader, BoundsAreReportedWithTheLimits) {
  const YamlDocument doc =
      YamlDocument::from_string("rate: 0\nprio: 100\nmargin: -0.1\n", "t.yaml");
  const YamlReader r = doc.root();
  EXPECT_NE(
      error_of([&] { r.get<double>("rate", greater_than(0.0)); }).find("rate: must be > 0 (got 0)"),
      std::string::npos);
  EXPECT_NE(error_of([&] {
              r.get<int>("prio", in_range(1, 99));
            }).find("prio: must be in [1, 99] (got 100)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              r.get_or<double>("margin", 0.2, at_least(0.0));
            }).find("margin: must be >= 0 (got -0.1)"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(r.get_or<double>("absent", 0.2, at_least(0.0)), 0.2);
}

TEST(YamlReader, MissingKeysAndWrongKindsNameTheFullPath) {
  const YamlDocument doc = YamlDocument::from_string(
      "joints:\n  - {name: a, ranges: {kp_min: 0}}\n  - {name: b, ranges: 5}\n", "t.yaml");
  const YamlReader joints = doc.root().seq("joints");
  EXPECT_NE(error_of([&] {
              joints.at(0).map("ranges").get<double>("kp_max");
            }).find("t.yaml:2: joints[0].ranges.kp_max: missing key"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              joints.at(1).map("ranges");
            }).find("joints[1].ranges: expected a map (got '5')"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { doc.root().map("joints"); }).find("joints: expected a map (got a sequence)"),
      std::string::npos);
}

TEST(YamlReader, UnknownAndDuplicateKeys) {
  {
    const YamlDocument doc = YamlDocument::from_string(
        "a: 1\nsub:\n  x: 1\n  y: 2\nlist:\n  - {k: 1, extra: 2}\n", "t.yaml");
    const YamlReader r = doc.root();
    r.get<int>("a");
    r.map("sub").get<int>("x");
    EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "t.yaml:4: sub.y: unknown key");
    r.map("sub").get<int>("y");
    r.seq("list").at(0).get<int>("k");
    EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "t.yaml:6: list[0].extra: unknown key");
    r.seq("list").at(0).skip("extra");
    EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "");
  }
  {
    const YamlDocument doc = YamlDocument::from_string("a: 1\na: 2\n", "t.yaml");
    doc.root().get<int>("a");
    EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "t.yaml:2: a: duplicate key");
  }
  {
    // A skipped section is not looked into.
    const YamlDocument doc =
        YamlDocument::from_string("other: {anything: [1, {x: 2}]}\n", "t.yaml");
    doc.root().skip("other");
    EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "");
  }
}

TEST(YamlReader, KeysOfANamedMapAreConsumed) {
  const YamlDocument doc = YamlDocument::from_string("posture: {b: 1.0, a: 2.0}\n", "t.yaml");
  const YamlReader p = doc.root().map("posture");
  const std::vector<std::string> keys = p.keys();
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0], "b");  // document order
  EXPECT_EQ(keys[1], "a");
  EXPECT_EQ(error_of([&] { doc.check_unknown_keys(); }), "");
  EXPECT_EQ(p.error("a", "nope").path(), "posture.a");
}

TEST(YamlReader, PathsResolveAgainstTheDocument) {
  const YamlDocument doc =
      YamlDocument::from_string("u: ../x/robot.urdf\nabs: /tmp/r.urdf\n", "t.yaml", "/etc/stride");
  EXPECT_EQ(doc.root().get_path("u"), std::filesystem::path("/etc/x/robot.urdf"));
  EXPECT_EQ(doc.root().get_path("abs"), std::filesystem::path("/tmp/r.urdf"));
}

}  // namespace
}  // namespace stride::firmware
