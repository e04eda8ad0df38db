// The can decode command on a small candump log with the motohawk known vectors
// (DESIGN.md section 5: recorded CAN traces use the candump log format).
#include <gtest/gtest.h>

#include <array>
#include <sstream>
#include <string>
#include <string_view>

#include "tests/support/temp_dir.hpp"
#include "tools/can_decode_command.hpp"

namespace traverse::drivers::vehicle {
namespace {

const std::string kMotohawk = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/dbc/motohawk.dbc";

const char* const kLog =
    "(1436509052.249713) can0 1F0#C006E00000000000\n"
    "(1436509052.449847) can0 123#0102\n"
    "(1436509052.650004) can0 1F0#0100200000000000\n"
    "this is not a candump line\n"
    "(1436509052.850131) can0 1F0#C006E0\n"
    "(1436509053.050246) can0 123#\n"
    "(1436509053.250371) can0 00000ABC#11\n"
    "(1436509053.450493) can0 1F0#R\n"
    "(14365x9053.5) can0 1F0#C006E00000000000\n";

TEST(CanDecode, JsonLinesWithKnownValues) {
  traverse::test::TempDir dir;
  CanDecodeOptions options{kMotohawk, dir.write("trace.log", kLog), true};
  std::ostringstream out;
  std::ostringstream err;
  ASSERT_EQ(run_can_decode(options, out, err), 0) << err.str();
  EXPECT_EQ(out.str(),
            "{\"t\":1436509052.249713,\"id\":496,\"message\":\"ExampleMessage\",\"signals\":"
            "{\"Temperature\":250.55,\"AverageRadius\":3.2,\"Enable\":1}}\n"
            "{\"t\":1436509052.650004,\"id\":496,\"message\":\"ExampleMessage\",\"signals\":"
            "{\"Temperature\":229.53,\"AverageRadius\":0,\"Enable\":0}}\n");
  const std::string e = err.str();
  EXPECT_NE(e.find("trace.log:4: not a candump log line"), std::string::npos) << e;
  EXPECT_NE(e.find("trace.log:9: not a candump log line"), std::string::npos) << e;
  EXPECT_NE(e.find("trace.log:5: ExampleMessage has 3 bytes, the DBC says 8"), std::string::npos)
      << e;
  EXPECT_NE(e.find("2 frames decoded, 3 with unknown id, 1 of wrong length, 2 malformed lines, 1 "
                   "remote, error or CAN FD frames skipped"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("unknown id 0x123: 2 frames\n"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown id 0x00000ABC: 1 frames\n"), std::string::npos) << e;
}

TEST(CanDecode, ReadableTableWithUnitsAndValueNames) {
  traverse::test::TempDir dir;
  CanDecodeOptions options{kMotohawk, dir.write("trace.log", kLog), false};
  std::ostringstream out;
  std::ostringstream err;
  ASSERT_EQ(run_can_decode(options, out, err), 0) << err.str();
  EXPECT_EQ(out.str(),
            "1436509052.249713  0x1F0  ExampleMessage  Temperature=250.55 degK  AverageRadius=3.2 "
            "m  Enable=1 - (Enabled)\n"
            "1436509052.650004  0x1F0  ExampleMessage  Temperature=229.53 degK  AverageRadius=0 "
            "m  Enable=0 - (Disabled)\n");
}

TEST(CanDecode, ANonFiniteFactorIsRefusedNotPrintedAsNan) {
  // Before: the DBC was accepted and --json printed "Temperature":nan, which no JSON reader takes.
  traverse::test::TempDir dir;
  const std::string dbc =
      dir.write("nan.dbc",
                "BO_ 496 ExampleMessage: 8 PCM1\n SG_ Temperature : 0|12@0- (nan,250) [0|0] "
                "\"degK\" PCM1\n");
  CanDecodeOptions options{dbc, dir.write("trace.log", kLog), true};
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(run_can_decode(options, out, err), 1);
  EXPECT_EQ(out.str().find("nan"), std::string::npos) << out.str();
  EXPECT_NE(err.str().find("nan.dbc:2:"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("'Temperature'"), std::string::npos) << err.str();
}

TEST(CanDecode, MissingFilesAndBadArguments) {
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(run_can_decode({"/no/such.dbc", "/no/such.log", false}, out, err), 1);
  EXPECT_NE(err.str().find("/no/such.dbc:0:0: cannot open file"), std::string::npos) << err.str();
  err.str("");
  EXPECT_EQ(run_can_decode({kMotohawk, "/no/such.log", false}, out, err), 1);
  EXPECT_NE(err.str().find("cannot read the log"), std::string::npos) << err.str();

  CanDecodeOptions options;
  std::string error;
  const std::array<std::string_view, 4> good = {"--dbc", "x.dbc", "trace.log", "--json"};
  ASSERT_TRUE(parse_can_decode_arguments(good, options, error)) << error;
  EXPECT_EQ(options.dbc_path, "x.dbc");
  EXPECT_EQ(options.log_path, "trace.log");
  EXPECT_TRUE(options.json);
  const std::array<std::string_view, 1> no_dbc = {"trace.log"};
  EXPECT_FALSE(parse_can_decode_arguments(no_dbc, options, error));
  EXPECT_NE(error.find("usage"), std::string::npos);
  const std::array<std::string_view, 4> bad = {"--dbc", "x.dbc", "a.log", "--yaml"};
  EXPECT_FALSE(parse_can_decode_arguments(bad, options, error));
  EXPECT_NE(error.find("--yaml"), std::string::npos);
}

}  // namespace
}  // namespace traverse::drivers::vehicle
