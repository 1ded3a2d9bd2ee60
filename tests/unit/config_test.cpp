// chassis::config: every error must say file, line, key path, what was
// expected and what was found. The tests assert on whole messages because the
// message is the product here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"

namespace chassis::config {

// A user type read through the customisation point.
struct Point2 {
  double x_m;
  double y_m;
};

template <>
struct Decode<Point2> {
  static std::string noun() { return "a point [x_m, y_m]"; }
  static Point2 from(const Node& node) {
    const auto xy = node.as<std::array<double, 2>>();
    return {xy[0], xy[1]};
  }
};

namespace {

// The Error thrown by `f`, or a test failure if none is.
Error error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no chassis::config::Error thrown";
  return Error("", 0, 0, "", "");
}

// Lines numbered so that the tests can name them.
constexpr const char* kSim = R"(# Simulated vehicle on one host.
hosts:
  - name: sim-pc
    address: 127.0.0.1
dds:
  vendor: fastdds
  domain_id: 42
services:
  teleop:
    device: keyboard
  planner:
    timeout_ms: 200
  fuzzy_pid:
    rate_hz: fast
    priority: 80
)";

TEST(ConfigError, WrongTypeNamesFileLineKeyPathExpectedAndFound) {
  const Node root = Node::parse(kSim, "deploy/sim.yaml");
  const Node pid = root.at("services").at("fuzzy_pid");
  const Error e = error_of([&] { pid.get<double>("rate_hz", positive); });
  EXPECT_STREQ(e.what(), "deploy/sim.yaml:14: services.fuzzy_pid.rate_hz: expected a number > 0, got 'fast'");
  EXPECT_EQ(e.file(), "deploy/sim.yaml");
  EXPECT_EQ(e.line(), 14);
  EXPECT_EQ(e.column(), 0);
  EXPECT_EQ(e.key_path(), "services.fuzzy_pid.rate_hz");
  EXPECT_EQ(e.message(), "expected a number > 0, got 'fast'");
}

TEST(ConfigError, WrongContainerKindNamesWhatWasFound) {
  const Node root = Node::parse("wheels:\n  radius_m: 0.225\ngains: [1, 2]\nname: [a]\n", "v.yaml");
  EXPECT_STREQ(error_of([&] { root.get<std::vector<double>>("wheels"); }).what(),
               "v.yaml:1: wheels: expected a sequence, got a mapping");
  EXPECT_STREQ(error_of([&] { root.at("gains").get<double>("kp"); }).what(),
               "v.yaml:3: gains: expected a mapping, got a sequence of 2 elements");
  EXPECT_STREQ(error_of([&] { root.get<std::string>("name"); }).what(),
               "v.yaml:4: name: expected a string, got a sequence of 1 element");
}

TEST(ConfigUnknownKeys, TypoIsReportedWithTheKeyThatWasAskedFor) {
  const Node root = Node::parse("fuzzy_pid:\n  priority: 80\n  rate_hx: 500\n", "pid.yaml");
  const Node pid = root.at("fuzzy_pid");
  // The typo makes get_or fall back to its default ...
  EXPECT_EQ(pid.get_or<double>("rate_hz", 1000.0), 1000.0);
  EXPECT_EQ(pid.get<int>("priority"), 80);
  // ... which is exactly what check_all_used exists to catch.
  const Error e = error_of([&] { root.check_all_used(); });
  EXPECT_STREQ(e.what(), "pid.yaml:3: fuzzy_pid.rate_hx: unknown key (did you mean 'rate_hz'?)");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key_path(), "fuzzy_pid.rate_hx");
}

TEST(ConfigUnknownKeys, TransposedLettersAreSuggested) {
  // Two edits for plain Levenshtein, too many for a four-letter key; one swap.
  const Node root = Node::parse("a: 1\nmdoe: 2\n", "t.yaml");
  EXPECT_EQ(root.get<int>("a"), 1);
  EXPECT_FALSE(root.has("mode"));
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(), "t.yaml:2: mdoe: unknown key (did you mean 'mode'?)");
}

TEST(ConfigUnknownKeys, DistantNamesGetNoSuggestionAndFurtherUnknownKeysAreListed) {
  const Node root = Node::parse("kp: 1\nki: 2\nmass: 3\nextra:\n  deep: 1\nwheels:\n  - {radius_m: 0.2, radus_m: 0.3}\n",
                                "t.yaml");
  EXPECT_EQ(root.get<int>("kp"), 1);
  EXPECT_EQ(root.get_or<double>("mass_kg", 2000.0), 2000.0);
  for (const Node& wheel : root.at("wheels").items()) EXPECT_EQ(wheel.get<double>("radius_m"), 0.2);
  // 'ki' is one edit from the read 'kp' but too short for that to mean a typo;
  // 'mass' is three edits from 'mass_kg'.
  const Error e = error_of([&] { root.check_all_used(); });
  EXPECT_STREQ(e.what(),
               "t.yaml:2: ki: unknown key; also unknown: mass (line 3), extra (line 4), wheels[0].radus_m (line 7)");
}

TEST(ConfigUnknownKeys, FullyReadDocumentPassesAndRecursionCoversSequences) {
  const Node root = Node::parse("wheels:\n  - radius_m: 0.225\n  - radius_m: 0.225\n    inertia_kgm2: 1.6\n", "w.yaml");
  for (const Node& wheel : root.at("wheels").items()) EXPECT_DOUBLE_EQ(wheel.get<double>("radius_m"), 0.225);
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(), "w.yaml:4: wheels[1].inertia_kgm2: unknown key");
  EXPECT_DOUBLE_EQ(root.at("wheels").items()[1].get<double>("inertia_kgm2"), 1.6);
  EXPECT_NO_THROW(root.check_all_used());
}

TEST(ConfigUnknownKeys, CheckCoversOnlyTheCallersSection) {
  const Node root = Node::parse("planner:\n  timeout_ms: 200\nfuzzy_pid:\n  rate_hz: 1000\n", "s.yaml");
  const Node planner = root.at("planner");
  EXPECT_EQ(planner.get<int>("timeout_ms"), 200);
  EXPECT_NO_THROW(planner.check_all_used());  // fuzzy_pid is someone else's
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(), "s.yaml:3: fuzzy_pid: unknown key");
  root.at("fuzzy_pid").mark_used();
  EXPECT_NO_THROW(root.check_all_used());
}

TEST(ConfigUnknownKeys, CopiesShareTrackingAndHasDoesNotCountAsReading) {
  const Node root = Node::parse("a: 1\nb: 2\n", "c.yaml");
  const Node copy = root;
  EXPECT_EQ(copy.get<int>("a"), 1);
  EXPECT_TRUE(root.has("b"));
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(), "c.yaml:2: b: unknown key");
  EXPECT_EQ(root.entries().size(), 2u);  // reading every entry is reading the keys
  EXPECT_NO_THROW(copy.check_all_used());
}

TEST(ConfigRequired, MissingKeyNamesTheMappingsLineAndTheFullPath) {
  const Node root = Node::parse("# header\nservices:\n  fuzzy_pid:\n    priority: 80\n", "deploy/sim.yaml");
  const Node pid = root.at("services").at("fuzzy_pid");
  const Error e = error_of([&] { pid.get<double>("rate_hz"); });
  EXPECT_STREQ(e.what(), "deploy/sim.yaml:3: services.fuzzy_pid.rate_hz: missing required key");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key_path(), "services.fuzzy_pid.rate_hz");
  EXPECT_STREQ(error_of([&] { root.at("planner"); }).what(), "deploy/sim.yaml:2: planner: missing required key");
}

TEST(ConfigRequired, MissingKeySuggestsAnUnreadKeyNearby) {
  const Node root = Node::parse("fuzzy_pid:\n  priority: 80\n  rate_hx: 500\n", "pid.yaml");
  EXPECT_STREQ(error_of([&] { root.at("fuzzy_pid").get<double>("rate_hz"); }).what(),
               "pid.yaml:1: fuzzy_pid.rate_hz: missing required key (did you mean 'rate_hx' on line 3?)");
}

TEST(ConfigRequired, OptionalReadsFallBackOnlyWhenTheKeyIsAbsent) {
  const Node root = Node::parse("rate_hz: fast\nname: ''\n", "o.yaml");
  EXPECT_EQ(root.get_or<int>("priority", 50), 50);
  EXPECT_EQ(root.find<int>("priority"), std::nullopt);
  EXPECT_EQ(root.find<std::string>("name"), std::optional<std::string>(""));
  // Present but wrong is an error, never the fallback.
  EXPECT_STREQ(error_of([&] { root.get_or<double>("rate_hz", 100.0); }).what(),
               "o.yaml:1: rate_hz: expected a number, got 'fast'");
  EXPECT_STREQ(error_of([&] { root.find<double>("rate_hz", positive); }).what(),
               "o.yaml:1: rate_hz: expected a number > 0, got 'fast'");
}

TEST(ConfigRequired, NullIsNotAValueButAnEmptySectionIsAnEmptyMapping) {
  const Node root = Node::parse("name:\nlabel: ~\nlogger:\n", "n.yaml");
  EXPECT_STREQ(error_of([&] { root.get<std::string>("name"); }).what(), "n.yaml:1: name: expected a string, got null");
  EXPECT_STREQ(error_of([&] { root.get_or<std::string>("label", "x"); }).what(),
               "n.yaml:2: label: expected a string, got null");
  const Node logger = root.at("logger");
  EXPECT_TRUE(logger.is_null());
  EXPECT_EQ(logger.get_or<int>("rotate_mb", 64), 64);
  EXPECT_STREQ(error_of([&] { logger.get<std::string>("dir"); }).what(), "n.yaml:3: logger.dir: missing required key");
}

TEST(ConfigMalformed, ParseErrorsCarryLineAndColumn) {
  const Error e = error_of([] { Node::parse("a:\n  b: 1\n c: 2\n", "bad.yaml"); });
  EXPECT_STREQ(e.what(), "bad.yaml:3:2: end of map not found");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 2);
  EXPECT_EQ(e.key_path(), "");

  EXPECT_STREQ(error_of([] { Node::parse("a: 1\n\tb: 2\n", "tab.yaml"); }).what(),
               "tab.yaml:2:1: illegal tab when looking for indentation");
  EXPECT_STREQ(error_of([] { Node::parse("speed: *max\n", "alias.yaml"); }).what(),
               "alias.yaml:1:8: the referenced anchor is not defined");
}

TEST(ConfigMalformed, StructuralProblemsAreFoundAtLoad) {
  EXPECT_STREQ(error_of([] { Node::parse("a: 1\nb: 2\na: 3\n", "d.yaml"); }).what(),
               "d.yaml:3: a: duplicate key (first defined on line 1)");
  EXPECT_STREQ(error_of([] { Node::parse("a: 1\n---\na: 2\n", "m.yaml"); }).what(),
               "m.yaml:3: a second YAML document ('---') starts here; a configuration file holds exactly one");
  std::string recursion_path = "loop";
  for (int i = 0; i < 64; ++i) recursion_path += "[0]";
  EXPECT_STREQ(error_of([] { Node::parse("loop: &x [*x]\n", "r.yaml"); }).what(),
               ("r.yaml:1: " + recursion_path + ": nested deeper than 64 levels (a recursive alias?)").c_str());
  EXPECT_STREQ(error_of([] { Node::parse("a: !!int 5\n", "tag.yaml"); }).what(),
               "tag.yaml:1: a: explicit tags such as 'tag:yaml.org,2002:int' are not supported; quote a value to "
               "make it a string");
  EXPECT_STREQ(error_of([] { Node::parse("? [1, 2]\n: x\n", "k.yaml"); }).what(),
               "k.yaml:1: a mapping key must be a string, not a sequence, mapping or null");
}

TEST(ConfigMalformed, EmptyDocumentIsAnEmptyMapping) {
  const Node root = Node::parse("# nothing configured\n", "e.yaml");
  EXPECT_TRUE(root.is_map());
  EXPECT_EQ(root.get_or<int>("priority", 10), 10);
  EXPECT_STREQ(error_of([&] { root.get<int>("priority"); }).what(), "e.yaml:1: priority: missing required key");
}

TEST(ConfigIntegers, RangeOfTheTargetTypeIsChecked) {
  const Node root = Node::parse(R"(u8: 300
i8: -129
i8_min: -128
neg: -1
i64_min: -9223372036854775808
i64_over: 9223372036854775808
u64_max: 18446744073709551615
u64_over: 18446744073709551616
)", "i.yaml");
  EXPECT_STREQ(error_of([&] { root.get<std::uint8_t>("u8"); }).what(),
               "i.yaml:1: u8: expected an integer in [0, 255], got '300'");
  EXPECT_STREQ(error_of([&] { root.get<std::int8_t>("i8"); }).what(),
               "i.yaml:2: i8: expected an integer in [-128, 127], got '-129'");
  EXPECT_EQ(root.get<std::int8_t>("i8_min"), -128);
  EXPECT_STREQ(error_of([&] { root.get<std::uint8_t>("u8", in_range(1, 99)); }).what(),
               "i.yaml:1: u8: expected an integer in [1, 99], got '300' (outside [0, 255], the range of the target "
               "type)");
  EXPECT_STREQ(error_of([&] { root.get<unsigned>("neg"); }).what(),
               "i.yaml:4: neg: expected an integer in [0, 4294967295], got '-1'");
  EXPECT_EQ(root.get<std::int64_t>("i64_min"), std::numeric_limits<std::int64_t>::min());
  EXPECT_STREQ(error_of([&] { root.get<std::int64_t>("i64_over"); }).what(),
               "i.yaml:6: i64_over: expected an integer in [-9223372036854775808, 9223372036854775807], got "
               "'9223372036854775808'");
  EXPECT_EQ(root.get<std::uint64_t>("u64_max"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_STREQ(error_of([&] { root.get<std::uint64_t>("u64_over"); }).what(),
               "i.yaml:8: u64_over: expected an integer in [0, 18446744073709551615], got '18446744073709551616'");
}

TEST(ConfigIntegers, OnlyIntegerSyntaxIsAccepted) {
  const Node root = Node::parse("half: 1.5\nexp: 1e3\ncob_id: 0x181\nmode: 0o17\nzero: 010\nq: '7'\nplus: +5\n", "s.yaml");
  EXPECT_STREQ(error_of([&] { root.get<int>("half"); }).what(), "s.yaml:1: half: expected an integer, got '1.5'");
  EXPECT_STREQ(error_of([&] { root.get<int>("exp"); }).what(), "s.yaml:2: exp: expected an integer, got '1e3'");
  EXPECT_EQ(root.get<std::uint16_t>("cob_id"), 0x181);
  EXPECT_EQ(root.get<int>("mode"), 017);
  EXPECT_STREQ(error_of([&] { root.get<int>("zero"); }).what(),
               "s.yaml:5: zero: expected an integer, got '010' (leading zeros are ambiguous in YAML: remove them, or "
               "write octal as 0o...)");
  EXPECT_STREQ(error_of([&] { root.get<int>("q"); }).what(),
               "s.yaml:6: q: expected an integer, got the quoted string '7'");
  EXPECT_EQ(root.get<int>("plus"), 5);
}

TEST(ConfigFloats, NanAndInfinityAreRejectedUnlessAllowed) {
  const Node root = Node::parse("gain: .nan\nlimit: .inf\nlow: -.Inf\nhuge: 1e999\nbig_f: 1e39\nword: nan\n", "f.yaml");
  EXPECT_STREQ(error_of([&] { root.get<double>("gain"); }).what(),
               "f.yaml:1: gain: expected a number, got '.nan' (not a finite number)");
  EXPECT_STREQ(error_of([&] { root.get<double>("limit", positive); }).what(),
               "f.yaml:2: limit: expected a number > 0, got '.inf' (not a finite number)");
  EXPECT_STREQ(error_of([&] { root.get<float>("low"); }).what(),
               "f.yaml:3: low: expected a number, got '-.Inf' (not a finite number)");
  EXPECT_EQ(root.get<double>("limit", allow_nonfinite), std::numeric_limits<double>::infinity());
  EXPECT_EQ(root.get<double>("low", allow_nonfinite), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(root.get<double>("gain", allow_nonfinite)));
  EXPECT_STREQ(error_of([&] { root.get<double>("huge"); }).what(),
               "f.yaml:4: huge: expected a number, got '1e999' (beyond the range of double)");
  EXPECT_STREQ(error_of([&] { root.get<float>("big_f"); }).what(),
               "f.yaml:5: big_f: expected a number, got '1e39' (beyond the range of float)");
  EXPECT_DOUBLE_EQ(root.get<double>("big_f"), 1e39);
  EXPECT_STREQ(error_of([&] { root.get<double>("word"); }).what(), "f.yaml:6: word: expected a number, got 'nan'");
}

TEST(ConfigFloats, YamlNumberForms) {
  const Node root = Node::parse("a: 100\nb: -0.5\nc: .25\nd: 2.\ne: 6.02e23\nf: +1E-3\n", "n.yaml");
  EXPECT_EQ(root.get<double>("a"), 100.0);
  EXPECT_EQ(root.get<double>("b"), -0.5);
  EXPECT_EQ(root.get<double>("c"), 0.25);
  EXPECT_EQ(root.get<double>("d"), 2.0);
  EXPECT_EQ(root.get<double>("e"), 6.02e23);
  EXPECT_FLOAT_EQ(root.get<float>("f"), 1e-3f);
}

TEST(ConfigBool, OnlyTrueAndFalse) {
  const Node root = Node::parse("a: true\nb: false\nc: yes\nd: 1\ne: True\nf: 'true'\n", "b.yaml");
  EXPECT_TRUE(root.get<bool>("a"));
  EXPECT_FALSE(root.get<bool>("b"));
  EXPECT_STREQ(error_of([&] { root.get<bool>("c"); }).what(), "b.yaml:3: c: expected true or false, got 'yes'");
  EXPECT_STREQ(error_of([&] { root.get<bool>("d"); }).what(), "b.yaml:4: d: expected true or false, got '1'");
  EXPECT_STREQ(error_of([&] { root.get<bool>("e"); }).what(), "b.yaml:5: e: expected true or false, got 'True'");
  EXPECT_STREQ(error_of([&] { root.get<bool>("f"); }).what(),
               "b.yaml:6: f: expected true or false, got the quoted string 'true'");
}

TEST(ConfigStrings, AnyScalarIsAStringAndMessagesShowItOnOneLine) {
  const Node root = Node::parse("iface: can0\nport: 7400\nnote: |\n  two\n  lines\n", "s.yaml");
  EXPECT_EQ(root.get<std::string>("iface"), "can0");
  EXPECT_EQ(root.get<std::string>("port"), "7400");
  EXPECT_EQ(root.get<std::string>("note"), "two\nlines\n");
  EXPECT_STREQ(error_of([&] { root.get<int>("note"); }).what(),
               "s.yaml:3: note: expected an integer, got the quoted string 'two\\nlines\\n'");
  // A pasted blob is cut short rather than flooding the terminal.
  const Node blob = Node::parse("gain: " + std::string(100, 'x') + "\n", "s.yaml");
  EXPECT_STREQ(error_of([&] { blob.get<double>("gain"); }).what(),
               ("s.yaml:1: gain: expected a number, got '" + std::string(60, 'x') + "...'").c_str());
}

constexpr const char* kVehicle = R"(vehicle:
  mass_kg: 2000
  wheels:
    - name: front_left
      radius_m: 0.225
    - name: front_right
      radius_m: 0.225
    - name: rear_left
      radius_m: -0.225
    - name: rear_right
      radius_m: 0.225
  limits_mps: [1.5, 1.5, 0]
)";

TEST(ConfigPaths, SequenceElementsHaveIndexedPathsAndTheirOwnLines) {
  const Node root = Node::parse(kVehicle, "deploy/vehicles/csam2013.yaml");
  const std::vector<Node> wheels = root.at("vehicle").at("wheels").items();
  ASSERT_EQ(wheels.size(), 4u);
  EXPECT_EQ(wheels[2].path(), "vehicle.wheels[2]");
  EXPECT_EQ(wheels[2].where(), "deploy/vehicles/csam2013.yaml:8");
  EXPECT_EQ(wheels[0].get<std::string>("name"), "front_left");
  EXPECT_STREQ(error_of([&] { wheels[2].get<double>("radius_m", positive); }).what(),
               "deploy/vehicles/csam2013.yaml:9: vehicle.wheels[2].radius_m: expected a number > 0, got '-0.225'");
  EXPECT_STREQ(error_of([&] { root.at("vehicle").get<std::vector<double>>("limits_mps", positive); }).what(),
               "deploy/vehicles/csam2013.yaml:12: vehicle.limits_mps[2]: expected a number > 0, got '0'");
}

TEST(ConfigPaths, LineNumbersAreTheRealOnes) {
  const std::string yaml = R"(# comment on line 1

top:            # line 3
  # comment on line 4
  scalar: 1     # line 5
  block_seq:    # line 6
    - 10        # line 7

    - 20        # line 9
  flow: [a, b]  # line 10
  value_below:  # line 11
    42
  nested:       # line 13
    deeper:     # line 14
      leaf: x   # line 15
)";
  // The file loader must report the same lines as parse().
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("chassis_config_lines_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << yaml;
  const Node root = Node::load_file(path);
  std::filesystem::remove(path);

  const Node top = root.at("top");
  EXPECT_EQ(top.line(), 3);
  EXPECT_EQ(top.at("scalar").line(), 5);
  EXPECT_EQ(top.at("block_seq").line(), 6);
  EXPECT_EQ(top.at("block_seq").items()[0].line(), 7);
  EXPECT_EQ(top.at("block_seq").items()[1].line(), 9);
  EXPECT_EQ(top.at("flow").line(), 10);
  EXPECT_EQ(top.at("flow").items()[1].line(), 10);
  EXPECT_EQ(top.at("value_below").line(), 12);
  EXPECT_EQ(top.at("nested").line(), 13);
  EXPECT_EQ(top.at("nested").at("deeper").line(), 14);
  EXPECT_EQ(top.at("nested").at("deeper").at("leaf").line(), 15);
  EXPECT_EQ(top.at("nested").at("deeper").at("leaf").where(), path.string() + ":15");
}

TEST(ConfigFiles, MissingFileAndDirectoryAreNamed) {
  const Error missing = error_of([] { Node::load_file("/nonexistent/chassis/sim.yaml"); });
  EXPECT_STREQ(missing.what(), "/nonexistent/chassis/sim.yaml: cannot open the configuration file: No such file or "
                               "directory");
  EXPECT_EQ(missing.file(), "/nonexistent/chassis/sim.yaml");
  EXPECT_EQ(missing.line(), 0);
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_STREQ(error_of([&] { Node::load_file(dir); }).what(), (dir + ": is a directory, not a configuration file").c_str());
}

TEST(ConfigFiles, ErrorsFromAFileNameThePathAsGiven) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("chassis_config_file_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "dds:\n  domain_id: 300\n  vendr: fastdds\n";
  const Node root = Node::load_file(path);
  std::ofstream(path) << "a: [\n";
  const Error malformed = error_of([&] { Node::load_file(path); });
  std::filesystem::remove(path);

  const Node dds = root.at("dds");
  EXPECT_STREQ(error_of([&] { dds.get<int>("domain_id", in_range(0, 232)); }).what(),
               (path.string() + ":2: dds.domain_id: expected an integer in [0, 232], got '300'").c_str());
  EXPECT_EQ(dds.get_or<std::string>("vendor", "fastdds"), "fastdds");
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(),
               (path.string() + ":3: dds.vendr: unknown key (did you mean 'vendor'?)").c_str());
  EXPECT_EQ(malformed.file(), path.string());
  EXPECT_EQ(malformed.line(), 2);
}

TEST(ConfigConstraints, DescribeWhatTheyAccept) {
  const Node root = Node::parse("a: -1\nb: 1.5\nc: 3\nd: 250000\ne: x\nf: 0\n", "c.yaml");
  EXPECT_STREQ(error_of([&] { root.get<int>("a", non_negative); }).what(), "c.yaml:1: a: expected an integer >= 0, got '-1'");
  EXPECT_STREQ(error_of([&] { root.get<double>("b", in_range(0.0, 1.0)); }).what(),
               "c.yaml:2: b: expected a number in [0, 1], got '1.5'");
  EXPECT_EQ(root.get<double>("b", in_range(0, 2)), 1.5);
  const auto power_of_two = satisfies("a power of two", [](int v) { return v > 0 && (v & (v - 1)) == 0; });
  EXPECT_STREQ(error_of([&] { root.get<int>("c", power_of_two); }).what(),
               "c.yaml:3: c: expected an integer (a power of two), got '3'");
  EXPECT_STREQ(error_of([&] { root.get<int>("d", one_of({125000, 500000, 1000000})); }).what(),
               "c.yaml:4: d: expected one of 125000, 500000, 1000000, got '250000'");
  EXPECT_EQ(root.get<std::uint32_t>("d", one_of({125000, 250000})), 250000u);
  EXPECT_STREQ(error_of([&] { root.get<std::string>("e", one_of({"can0", "vcan0"})); }).what(),
               "c.yaml:5: e: expected one of 'can0', 'vcan0', got 'x'");
  EXPECT_EQ(root.get_or<double>("g", -1.0, positive), -1.0);  // the fallback is the caller's, not checked
  EXPECT_STREQ(error_of([&] { root.get_or<std::uint8_t>("f", 1, positive); }).what(),
               "c.yaml:6: f: expected an integer > 0, got '0'");
  // A range check on an unsigned target with a signed bound compares correctly.
  EXPECT_EQ(root.get<std::uint8_t>("c", in_range(-1, 5)), 3);
}

enum class Vendor { FastDds, CycloneDds };

TEST(ConfigEnums, ErrorListsTheAllowedSpellings) {
  const Node root = Node::parse("vendor: cyclonedds\nother: fastrtps\nthird: cyclone_dds\n", "e.yaml");
  const Choices<Vendor> vendors = {{"fastdds", Vendor::FastDds}, {"cyclonedds", Vendor::CycloneDds}};
  EXPECT_EQ(root.get_enum("vendor", vendors), Vendor::CycloneDds);
  EXPECT_EQ(root.get_enum_or("missing", Vendor::FastDds, vendors), Vendor::FastDds);
  EXPECT_STREQ(error_of([&] { root.get_enum("other", vendors); }).what(),
               "e.yaml:2: other: expected one of 'fastdds', 'cyclonedds', got 'fastrtps'");
  EXPECT_STREQ(error_of([&] {
                 root.get_enum<Vendor>("third", {{"fastdds", Vendor::FastDds}, {"cyclonedds", Vendor::CycloneDds}});
               }).what(),
               "e.yaml:3: third: expected one of 'fastdds', 'cyclonedds', got 'cyclone_dds' (did you mean "
               "'cyclonedds'?)");
}

TEST(ConfigContainers, ArraysHaveExactLengthAndUserTypesDecode) {
  const Node root = Node::parse("radii_m: [0.225, 0.225, 0.225]\norigin: [1.0, -2.5]\nbad: [1, x]\n", "a.yaml");
  EXPECT_STREQ(error_of([&] { root.get<std::array<double, 4>>("radii_m"); }).what(),
               "a.yaml:1: radii_m: expected a sequence of 4 elements, got a sequence of 3 elements");
  EXPECT_EQ((root.get<std::array<double, 3>>("radii_m", positive)), (std::array<double, 3>{0.225, 0.225, 0.225}));
  EXPECT_EQ(root.get<std::vector<double>>("radii_m").size(), 3u);
  const Point2 origin = root.get<Point2>("origin");
  EXPECT_EQ(origin.x_m, 1.0);
  EXPECT_EQ(origin.y_m, -2.5);
  EXPECT_STREQ(error_of([&] { root.get<std::vector<int>>("bad"); }).what(),
               "a.yaml:3: bad[1]: expected an integer, got 'x'");
  EXPECT_STREQ(error_of([&] { root.get<Point2>("radii_m"); }).what(),
               "a.yaml:1: radii_m: expected a sequence of 2 elements, got a sequence of 3 elements");
  // A constraint on the container itself, rather than on its elements.
  const auto four_wheels = satisfies("one per wheel", [](const std::vector<double>& v) { return v.size() == 4; });
  EXPECT_STREQ(error_of([&] { root.get<std::vector<double>>("radii_m", four_wheels); }).what(),
               "a.yaml:1: radii_m: expected a sequence (one per wheel), got a sequence of 3 elements");
}

TEST(ConfigEntries, MappingEntriesComeInFileOrder) {
  const Node root = Node::parse("services:\n  teleop: {}\n  planner: {}\n  fuzzy_pid: {}\n", "o.yaml");
  std::vector<std::string> names;
  for (const auto& [name, node] : root.at("services").entries()) {
    names.push_back(name);
    EXPECT_EQ(node.path(), "services." + name);
    EXPECT_TRUE(node.is_map());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"teleop", "planner", "fuzzy_pid"}));
  EXPECT_NO_THROW(root.check_all_used());
}

TEST(ConfigMerge, MergeKeysFollowTheYamlRules) {
  const Node root = Node::parse(R"(defaults: &defaults
  priority: 50
  restart: always
rt: &rt
  priority: 90
  cpu: 2
fuzzy_pid:
  <<: [*rt, *defaults]
  restart: never
)", "m.yaml");
  const Node pid = root.at("fuzzy_pid");
  EXPECT_EQ(pid.get<int>("priority"), 90);                 // the first source wins ...
  EXPECT_EQ(pid.get<std::string>("restart"), "never");      // ... and explicit keys win over all
  root.at("defaults").mark_used();
  root.at("rt").mark_used();
  // An unread merged key is reported where it is written: at the anchor.
  EXPECT_STREQ(error_of([&] { root.check_all_used(); }).what(), "m.yaml:6: fuzzy_pid.cpu: unknown key");
}

TEST(ConfigOwnValidation, FailAndWhereLocateTheCallersMessages) {
  const Node root = Node::parse("wheels:\n  - radius_m: 0.2\n  - radius_m: 0.3\n", "v.yaml");
  const std::vector<Node> wheels = root.at("wheels").items();
  EXPECT_EQ(root.at("wheels").where(), "v.yaml:1");
  EXPECT_STREQ(error_of([&] { wheels[1].fail("radius differs from wheels[0] (0.2 m)"); }).what(),
               "v.yaml:3: wheels[1]: radius differs from wheels[0] (0.2 m)");
  EXPECT_STREQ(error_of([&] { root.at("wheels").fail_expected("four wheels"); }).what(),
               "v.yaml:1: wheels: expected four wheels, got a sequence of 2 elements");
}


TEST(ConfigLoad, ADeviceIsRefusedInsteadOfReadForever) {
  // `vehicle: /dev/zero` once meant a service that never finished starting.
  EXPECT_STREQ(error_of([] { Node::load_file("/dev/zero"); }).what(),
               "/dev/zero: is not a regular file, so not a configuration file");
}

// ---- ranges and the rules a reader asked for ------------------------------

TEST(ConfigRanges, NumbersInRangeMessagesArePlainDigits) {
  const Node root = Node::parse("timeout_ms: 1e308\nsmall: 0.0000001\n", "r.yaml");
  EXPECT_STREQ(error_of([&] { root.get<double>("timeout_ms", in_range(10.0, 2000.0)); }).what(),
               "r.yaml:1: timeout_ms: expected a number in [10, 2000], got '1e308'");
  EXPECT_STREQ(error_of([&] { root.get<double>("small", in_range(1e-6, 1e10)); }).what(),
               "r.yaml:2: small: expected a number in [0.000001, 10000000000], got '0.0000001'");
  // Too long for plain digits: an exponent.
  EXPECT_STREQ(error_of([&] { root.get<double>("timeout_ms", in_range(0.0, 1e300)); }).what(),
               "r.yaml:1: timeout_ms: expected a number in [0, 1e+300], got '1e308'");
}

TEST(ConfigRanges, MagnitudeInRangeKeepsTheSignAndRefusesZero) {
  const Node root = Node::parse("a: -0.5\nb: 0\nc: 2e7\n", "m.yaml");
  EXPECT_EQ(root.get<double>("a", magnitude_in_range(1e-6, 1e6)), -0.5);
  EXPECT_STREQ(error_of([&] { root.get<double>("b", magnitude_in_range(1e-6, 1e6)); }).what(),
               "m.yaml:2: b: expected a number with magnitude in [0.000001, 1000000], got '0'");
  EXPECT_STREQ(error_of([&] { root.get<double>("c", magnitude_in_range(1e-6, 1e6)); }).what(),
               "m.yaml:3: c: expected a number with magnitude in [0.000001, 1000000], got '2e7'");
}

TEST(ConfigRanges, InRangeOrInfTakesPlusInfinityOnly) {
  const Node root = Node::parse("off: .inf\nneg: -.inf\nnan: .nan\nbig: 1e9\nok: 60\n", "i.yaml");
  const auto c = in_range_or_inf(0.001, 100000.0);
  EXPECT_EQ(root.get<double>("off", c), std::numeric_limits<double>::infinity());
  EXPECT_EQ(root.get<double>("ok", c), 60.0);
  for (const char* key : {"neg", "nan", "big"}) {
    EXPECT_NE(std::string(error_of([&] { root.get<double>(key, c); }).what())
                  .find("expected a number in [0.001, 100000] or .inf"),
              std::string::npos)
        << key;
  }
}

TEST(ConfigRules, EveryTypedReadIsRecordedOncePresentOrNot) {
  const Node root = Node::parse("a: 1\nwheels:\n  - {r: 0.2}\n  - {r: 0.3}\nv: [1, 2]\n", "rules.yaml");
  root.get<double>("a", in_range(0.0, 5.0));
  root.get_or<int>("missing", 3, in_range(1, 9));
  (void)root.find<double>("absent");
  for (const Node& w : root.at("wheels").items()) w.get<double>("r", in_range(0.02, 1.0));
  (void)root.get<std::vector<int>>("v", in_range(0, 10));
  (void)root.get_or<std::vector<double>>("none", {}, in_range(-1.0, 1.0));
  std::vector<std::pair<std::string, std::string>> got;
  for (const Rule& r : root.rules()) got.emplace_back(r.path, r.expected);
  const std::vector<std::pair<std::string, std::string>> want = {
      {"a", "a number in [0, 5]"},
      {"missing", "an integer in [1, 9]"},
      {"absent", "a number"},
      {"wheels[].r", "a number in [0.02, 1]"},  // both elements: one rule
      {"v", "a sequence"},
      {"v[]", "an integer in [0, 10]"},
      {"none", "a sequence"},
      {"none[]", "a number in [-1, 1]"},
  };
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace chassis::config
