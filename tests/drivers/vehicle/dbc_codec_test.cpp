// DBC parser and signal codec against the cantools test files and hand-derived bit layouts
// (DESIGN.md section 5).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "tests/drivers/vehicle/round_trip.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::drivers::vehicle {
namespace {

using Frame = std::array<std::uint8_t, 8>;
using Values = std::array<DecodedSignal, kMaxSignalsPerMessage>;

std::string fixture(const std::string& name) {
  return std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/dbc/" + name;
}

std::unique_ptr<Dbc> load(const std::string& name) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  EXPECT_TRUE(dbc->load_file(fixture(name), error)) << error.to_string();
  return dbc;
}

std::unique_ptr<Dbc> parse_ok(const std::string& text) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  EXPECT_TRUE(dbc->parse(text, "inline.dbc", error)) << error.to_string();
  return dbc;
}

rcs::ConfigError parse_error(const std::string& text) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  EXPECT_FALSE(dbc->parse(text, "inline.dbc", error));
  EXPECT_TRUE(dbc->messages().empty());
  return error;
}

double value_of(const Dbc& dbc, const DbcMessage& m, const Values& v, std::string_view name) {
  const std::uint16_t i = dbc.find_signal(m, name);
  EXPECT_NE(i, kNoIndex) << name;
  return i == kNoIndex ? 0.0 : v[i].physical;
}

TEST(Dbc, ParsesMotohawk) {
  auto dbc = load("motohawk.dbc");
  ASSERT_EQ(dbc->messages().size(), 1u);
  const DbcMessage& m = dbc->messages()[0];
  EXPECT_EQ(m.name.view(), "ExampleMessage");
  EXPECT_EQ(m.id, 496u);
  EXPECT_FALSE(m.extended);
  EXPECT_EQ(m.dlc, 8);
  EXPECT_EQ(dbc->node_name(m.sender), "PCM1");
  ASSERT_EQ(m.signal_count, 3);
  const DbcSignal& t = dbc->signals_of(m)[0];
  EXPECT_EQ(t.name.view(), "Temperature");
  EXPECT_EQ(t.start_bit, 0);
  EXPECT_EQ(t.length, 12);
  EXPECT_EQ(t.byte_order, ByteOrder::kMotorola);
  EXPECT_TRUE(t.is_signed);
  EXPECT_DOUBLE_EQ(t.factor, 0.01);
  EXPECT_DOUBLE_EQ(t.offset, 250);
  EXPECT_DOUBLE_EQ(t.minimum, 229.52);
  EXPECT_DOUBLE_EQ(t.maximum, 270.47);
  EXPECT_EQ(t.unit.view(), "degK");
  // Receivers PCM1 and FOO.
  EXPECT_EQ(t.receivers, 0b11u);
  const DbcSignal& enable = dbc->signals_of(m)[2];
  EXPECT_EQ(dbc->value_text(enable, 1), "Enabled");
  EXPECT_EQ(dbc->value_text(enable, 0), "Disabled");
  EXPECT_EQ(dbc->value_text(enable, 2), "");
  EXPECT_EQ(dbc->find_message(496, false), &m);
  EXPECT_EQ(dbc->find_message(496, true), nullptr);
  EXPECT_EQ(dbc->find_message(497, false), nullptr);
}

TEST(Codec, MotohawkKnownVectors) {
  auto dbc = load("motohawk.dbc");
  const DbcMessage& m = dbc->messages()[0];
  Values v{};
  const DbcMessage* found = nullptr;
  ASSERT_EQ(decode_frame(*dbc, 496, false, Frame{0xC0, 0x06, 0xE0, 0, 0, 0, 0, 0}, 8, v, found),
            CodecError::kNone);
  EXPECT_EQ(found, &m);
  EXPECT_NEAR(value_of(*dbc, m, v, "Temperature"), 250.55, 1e-9);
  EXPECT_NEAR(value_of(*dbc, m, v, "AverageRadius"), 3.2, 1e-9);
  EXPECT_NEAR(value_of(*dbc, m, v, "Enable"), 1, 1e-12);
  ASSERT_EQ(decode(*dbc, m, Frame{0x01, 0x00, 0x20, 0, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_NEAR(value_of(*dbc, m, v, "Temperature"), 229.53, 1e-9);
  EXPECT_NEAR(value_of(*dbc, m, v, "AverageRadius"), 0, 1e-12);
  EXPECT_NEAR(value_of(*dbc, m, v, "Enable"), 0, 1e-12);
  EXPECT_EQ(v[0].raw, -2047);  // 0x801 sign-extended

  // And the other way: the same physical values give the same bytes.
  Frame data{};
  EncodeReport report;
  ASSERT_EQ(encode(*dbc, m, std::array<double, 3>{250.55, 3.2, 1}, data, report),
            CodecError::kNone);
  EXPECT_EQ(data, (Frame{0xC0, 0x06, 0xE0, 0, 0, 0, 0, 0}));
  ASSERT_EQ(encode(*dbc, m, std::array<double, 3>{229.53, 0, 0}, data, report), CodecError::kNone);
  EXPECT_EQ(data, (Frame{0x01, 0x00, 0x20, 0, 0, 0, 0, 0}));
  EXPECT_EQ(report.clamped_to_limits, 0);
  EXPECT_EQ(report.clamped_to_raw, 0);
}

TEST(Codec, EncodeClampsToLimitsAndRawRangeAndCounts) {
  auto dbc = load("motohawk.dbc");
  const DbcMessage& m = dbc->messages()[0];
  Frame data{};
  EncodeReport report;
  // Temperature above its maximum 270.47; AverageRadius above [0|5]; Enable has [0|0] (no
  // limits) so 3 only clamps to its 1-bit raw range.
  ASSERT_EQ(encode(*dbc, m, std::array<double, 3>{400.0, 9.0, 3.0}, data, report),
            CodecError::kNone);
  EXPECT_EQ(report.clamped_to_limits, 2);
  EXPECT_EQ(report.clamped_to_raw, 1);
  Values v{};
  ASSERT_EQ(decode(*dbc, m, data, 8, v), CodecError::kNone);
  EXPECT_NEAR(v[0].physical, 270.47, 1e-9);
  EXPECT_NEAR(v[1].physical, 5.0, 1e-9);
  EXPECT_EQ(v[2].raw, 1);
}

TEST(Codec, WrongLengthAndUnknownIdAreErrorValues) {
  auto dbc = load("motohawk.dbc");
  Values v{};
  const DbcMessage* found = nullptr;
  EXPECT_EQ(decode_frame(*dbc, 0x123, false, Frame{}, 8, v, found), CodecError::kUnknownId);
  EXPECT_EQ(found, nullptr);
  EXPECT_EQ(decode_frame(*dbc, 496, false, Frame{}, 7, v, found), CodecError::kWrongLength);
  std::array<DecodedSignal, 2> small{};
  EXPECT_EQ(decode(*dbc, dbc->messages()[0], Frame{}, 8, small), CodecError::kBufferTooSmall);
  EXPECT_STREQ(to_string(CodecError::kUnknownId), "unknown id");
}

// Hand-derived layouts of signals that cross byte boundaries.
TEST(Codec, IntelAndMotorolaBitLayoutsByHand) {
  auto dbc = parse_ok(
      "BO_ 1 M: 8 Vector__XXX\n"
      " SG_ IntelCross : 4|12@1+ (1,0) [0|0] \"\" Vector__XXX\n"
      " SG_ MotoCross : 19|12@0+ (1,0) [0|0] \"\" Vector__XXX\n"
      " SG_ IntelSigned : 34|6@1- (1,0) [0|0] \"\" Vector__XXX\n"
      " SG_ MotoSigned : 45|10@0- (1,0) [0|0] \"\" Vector__XXX\n");
  const DbcMessage& m = dbc->messages()[0];
  const auto s = dbc->signals_of(m);
  // IntelCross raw 0xABC: bits 4..15, so byte 0 high nibble C, byte 1 AB.
  // MotoCross raw 0xABC: MSB at bit 19 (byte 2, bit 3): byte 2 low nibble A, byte 3 BC.
  // IntelSigned -2 (0b111110) at bits 34..39: byte 4 = 0b11111000.
  // MotoSigned -3 (0b1111111101): MSB at bit 45 (byte 5, bit 5): byte 5 bits 5..0 = 111111,
  // byte 6 bits 7..4 = 1101.
  const Frame expected{0xC0, 0xAB, 0x0A, 0xBC, 0xF8, 0x3F, 0xD0, 0x00};
  Frame data{};
  EncodeReport report;
  ASSERT_EQ(encode(*dbc, m, std::array<double, 4>{0xABC, 0xABC, -2, -3}, data, report),
            CodecError::kNone);
  EXPECT_EQ(data, expected);
  EXPECT_EQ(extract_raw(s[0], expected), 0xABCu);
  EXPECT_EQ(extract_raw(s[1], expected), 0xABCu);
  EXPECT_EQ(extract_raw(s[2], expected), 0x3Eu);
  EXPECT_EQ(extract_raw(s[3], expected), 0x3FDu);
  Values v{};
  ASSERT_EQ(decode(*dbc, m, expected, 8, v), CodecError::kNone);
  EXPECT_EQ(v[2].raw, -2);
  EXPECT_EQ(v[3].raw, -3);
  EXPECT_DOUBLE_EQ(v[3].physical, -3.0);
  // insert_raw leaves the other bits alone.
  Frame ones;
  ones.fill(0xFF);
  insert_raw(s[1], 0, ones);
  EXPECT_EQ(ones, (Frame{0xFF, 0xFF, 0xF0, 0x00, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(Codec, SignedDbcKnownAnswers) {
  auto dbc = load("signed.dbc");
  ASSERT_EQ(dbc->messages().size(), 11u);
  Values v{};
  const auto check = [&](std::uint32_t id, const Frame& data, std::string_view name,
                         double expected) {
    const DbcMessage* m = dbc->find_message(id, false);
    ASSERT_NE(m, nullptr);
    ASSERT_EQ(decode(*dbc, *m, data, 8, v), CodecError::kNone);
    EXPECT_EQ(value_of(*dbc, *m, v, name), expected) << name;
  };
  // s8big is 0|8@0-: bit 0 of byte 0 is its MSB, then byte 1 bits 7..1.
  check(10, Frame{0x01, 0, 0, 0, 0, 0, 0, 0}, "s8big", -128);
  check(10, Frame{0x01, 0, 0, 0, 0, 0, 0, 0}, "s7", 0);
  check(10, Frame{0xFE, 0, 0, 0, 0, 0, 0, 0}, "s7", -1);
  check(9, Frame{0x7F, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, "s63big", -1);
  check(9, Frame{0x40, 0, 0, 0, 0, 0, 0, 0}, "s63big", -4611686018427387904.0);
  check(7, Frame{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE}, "s63big", -1);
  check(3, Frame{0x80, 0, 0, 0, 0, 0, 0, 0}, "s64big", -9223372036854775808.0);
  check(2, Frame{0, 0, 0, 0, 0, 0, 0, 0x80}, "s64", -9223372036854775808.0);
  check(2, Frame{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F}, "s64", 9223372036854775807.0);
  check(1, Frame{0xFF, 0xFF, 0xFF, 0xFF, 0x01, 0, 0, 0}, "s33", -1);
  check(1, Frame{0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0, 0, 0}, "s33", 4294967295.0);
  check(5, Frame{0x80, 0, 0, 0, 0, 0, 0, 0}, "s32big", -2147483648.0);
  check(4, Frame{0x80, 0, 0, 0, 0, 0, 0, 0}, "s33big", -4294967296.0);
  check(0, Frame{0xFF, 0xFF, 0xFF, 0x7F, 0, 0, 0, 0}, "s32", 2147483647.0);
  EXPECT_GT(test::round_trip_every_message(*dbc, 50, 1), 500);
}

TEST(Codec, MultiplexedSignalsFollowTheMultiplexor) {
  auto dbc = load("multiplex.dbc");
  ASSERT_EQ(dbc->messages().size(), 1u);
  const DbcMessage& m = dbc->messages()[0];
  EXPECT_TRUE(m.extended);
  EXPECT_EQ(m.id, 0x123456u);
  EXPECT_EQ(dbc->find_message(0x123456, true), &m);
  EXPECT_EQ(dbc->find_message(0x123456, false), nullptr);
  ASSERT_NE(m.multiplexor, kNoIndex);
  const auto present = [&](const Values& v, std::string_view name) {
    return v[dbc->find_signal(m, name)].present;
  };
  Values v{};
  // Multiplexor 24 (bits 2..7 of byte 0), BIT_A (bit 26) and BIT_L (bit 24) set.
  ASSERT_EQ(decode(*dbc, m, Frame{24 << 2, 0, 0, 0x05, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_EQ(value_of(*dbc, m, v, "Multiplexor"), 24);
  EXPECT_TRUE(present(v, "BIT_A"));
  EXPECT_EQ(value_of(*dbc, m, v, "BIT_A"), 1);
  EXPECT_EQ(value_of(*dbc, m, v, "BIT_L"), 1);
  EXPECT_EQ(value_of(*dbc, m, v, "BIT_K"), 0);
  // Multiplexor 8: only the m8 signals.
  ASSERT_EQ(decode(*dbc, m, Frame{8 << 2, 0, 0, 0x05, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_FALSE(present(v, "BIT_A"));
  EXPECT_TRUE(present(v, "BIT_L"));
  EXPECT_EQ(value_of(*dbc, m, v, "BIT_L"), 1);
  // 16 selects BIT_L only through SG_MUL_VAL_ (8-8, 16-16, 24-24).
  ASSERT_EQ(decode(*dbc, m, Frame{16 << 2, 0, 0, 0, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_TRUE(present(v, "BIT_L"));
  EXPECT_FALSE(present(v, "BIT_K"));
  // 9 selects nothing but the multiplexor.
  ASSERT_EQ(decode(*dbc, m, Frame{9 << 2, 0, 0, 0xFF, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  for (std::size_t i = 0; i < m.signal_count; ++i)
    EXPECT_EQ(v[i].present, i == m.multiplexor);
  // Encoding with multiplexor 8 leaves the m24-only bits clear even when their values are 1.
  std::array<double, kMaxSignalsPerMessage> values{};
  values.fill(1.0);
  values[m.multiplexor] = 8;
  Frame data{};
  EncodeReport report;
  ASSERT_EQ(encode(*dbc, m, values, data, report), CodecError::kNone);
  // BIT_L (24), BIT_G (23), BIT_C (19), BIT_J (18).
  EXPECT_EQ(data, (Frame{8 << 2, 0, 0x8C, 0x01, 0, 0, 0, 0}));
  EXPECT_GT(test::round_trip_every_message(*dbc, 100, 2), 200);
}

// Issue 29 item 6: the DBC is read as every start-up file is: a FIFO given as the DBC is refused
// at once (opened without blocking), a folder too, each naming the file and the reason.
TEST(Dbc, AFifoOrAFolderGivenAsTheDbcIsRefusedNotWaitedOn) {
  traverse::test::TempDir dir;
  const std::string fifo = (dir.path() / "vehicle.dbc").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, dir.path().string()}) {
    auto dbc = std::make_unique<Dbc>();
    rcs::ConfigError error;
    EXPECT_FALSE(dbc->load_file(path, error)) << path;
    EXPECT_EQ(error.file, path);
    EXPECT_FALSE(error.reason.empty()) << path;
  }
}

TEST(Dbc, ValueTablesOfChoices) {
  auto dbc = load("choices.dbc");
  const DbcMessage* m = dbc->find_message(0, false);
  ASSERT_NE(m, nullptr);
  const DbcSignal& foo = dbc->signals_of(*m)[0];
  EXPECT_EQ(foo.value_count, 8);
  EXPECT_EQ(dbc->value_text(foo, -5), "A negative value");
  EXPECT_EQ(dbc->value_text(foo, 0), "With space");
  EXPECT_EQ(dbc->value_text(foo, 4), "unused 2");
  Values v{};
  ASSERT_EQ(decode(*dbc, *m, Frame{0xFB, 0, 0, 0, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_EQ(v[0].raw, -5);
  EXPECT_EQ(dbc->value_text(foo, v[0].raw), "A negative value");
}

TEST(Dbc, ParsesTheLargeAbsFileAndRoundTrips) {
  auto dbc = load("abs.dbc");
  EXPECT_EQ(dbc->messages().size(), 18u);
  EXPECT_EQ(dbc->signals().size(), 89u);
  const DbcMessage* m = dbc->find_message(1346, false);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->name.view(), "BREMSE_52");
  EXPECT_EQ(dbc->signals_of(*m)[m->multiplexor].name.view(), "Mplx_SW_Info");
  // Lookup by id over the sorted table finds every message.
  for (const DbcMessage& each : dbc->messages())
    EXPECT_EQ(dbc->find_message(each.id, each.extended), &each);
  // BREMSE_33 wheel speeds: 0x0640 * 0.015625 = 25 m/s.
  const DbcMessage* speeds = dbc->find_message(835, false);
  ASSERT_NE(speeds, nullptr);
  Values v{};
  ASSERT_EQ(decode(*dbc, *speeds, Frame{0x40, 0x06, 0, 0, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_DOUBLE_EQ(value_of(*dbc, *speeds, v, "whlspeed_FL"), 25.0);
  EXPECT_GT(test::round_trip_every_message(*dbc, 20, 3), 1000);
}

TEST(Dbc, RefusesASignalOutsideItsFrame) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  ASSERT_FALSE(dbc->load_file(fixture("bad_message_length.dbc"), error));
  EXPECT_EQ(error.line, 40);
  const std::string text = error.to_string();
  EXPECT_NE(text.find("bad_message_length.dbc:40:2: "), std::string::npos) << text;
  EXPECT_NE(text.find("'Signal1'"), std::string::npos) << text;
  EXPECT_NE(text.find("outside message 'Message1' of 1 bytes"), std::string::npos) << text;
}

TEST(Dbc, MotorolaFrameCheckUsesTheSawtoothNumbering) {
  // 7|16@0+ is bytes 0 and 1: fits 2 bytes, although 7 + 16 > 16.
  auto dbc = parse_ok("BO_ 1 A: 2 X\n SG_ S : 7|16@0+ (1,0) [0|0] \"\" X\n");
  EXPECT_EQ(bytes_needed(dbc->signals()[0]), 2u);
  // 0|9@0+ is bit 0 of byte 0, then byte 1: needs 2 bytes although 0 + 9 = 9.
  EXPECT_NE(
      parse_error("BO_ 1 A: 1 X\n SG_ S : 0|9@0+ (1,0) [0|0] \"\" X\n").reason.find("lies outside"),
      std::string::npos);
  parse_ok("BO_ 1 A: 2 X\n SG_ S : 0|9@0+ (1,0) [0|0] \"\" X\n");
  // 56|16@0+ would run past the 8th byte.
  EXPECT_NE(parse_error("BO_ 1 A: 8 X\n SG_ S : 56|16@0+ (1,0) [0|0] \"\" X\n")
                .reason.find("lies outside"),
            std::string::npos);
}

TEST(Dbc, SyntaxErrorsCarryLineAndColumn) {
  rcs::ConfigError e =
      parse_error("VERSION \"\"\n\nBO_ 5 A: 8 X\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" X\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.column, 14);
  EXPECT_NE(e.reason.find("byte order"), std::string::npos) << e.reason;
  e = parse_error("BO_ 5 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0 \"\" X\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(e.reason.find("expected ']'"), std::string::npos) << e.reason;
  e = parse_error("BO_ 2048 A: 8 X\n");
  EXPECT_NE(e.reason.find("11 bits"), std::string::npos) << e.reason;
  e = parse_error("BO_ 5 A: 9 X\n");
  EXPECT_NE(e.reason.find("at most 8 bytes"), std::string::npos) << e.reason;
  e = parse_error("BO_ 5 A: 8 X\nBO_ 5 B: 8 X\n");
  EXPECT_NE(e.reason.find("defined twice"), std::string::npos) << e.reason;
  e = parse_error("BO_ 5 A: 8 X\n SG_ S m3 : 0|8@1+ (1,0) [0|0] \"\" X\n");
  EXPECT_NE(e.reason.find("no multiplexor"), std::string::npos) << e.reason;
  e = parse_error("BO_ 5 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\nVAL_ 5 T 1 \"one\" ;\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_NE(e.reason.find("no signal 'T'"), std::string::npos) << e.reason;
  e = parse_error("CM_ \"never closed;\n");
  EXPECT_FALSE(e.reason.empty());
  e = parse_error("BO_ 5 A: 8 X\n SG_ S : 0|32@1- (1,0) [0|0] \"\" X\nSIG_VALTYPE_ 5 S : 1;\n");
  EXPECT_NE(e.reason.find("floating point"), std::string::npos) << e.reason;
  auto dbc = std::make_unique<Dbc>();
  EXPECT_FALSE(dbc->load_file(fixture("no_such.dbc"), e));
  EXPECT_EQ(e.line, 0);
}

TEST(Dbc, RefusesNonFiniteNumbersNamingTheSignal) {
  // from_chars reads "nan" and "inf"; a factor or offset like that makes every value NaN.
  const char* const kCases[][2] = {
      {"(nan,0) [0|0]", "factor"},   {"(inf,0) [0|0]", "factor"},
      {"(-inf,0) [0|0]", "factor"},  {"(1,nan) [0|0]", "offset"},
      {"(1,0) [-inf|0]", "minimum"}, {"(1,0) [0|+inf]", "maximum"},
      {"(1,0) [NAN|0]", "minimum"},  {"(1,0) [0|infinity]", "maximum"},
  };
  for (const auto& c : kCases) {
    const std::string text =
        std::string("BO_ 1 A: 8 X\n SG_ Speed : 0|16@1+ ") + c[0] + " \"\" X\n";
    const rcs::ConfigError e = parse_error(text);
    EXPECT_EQ(e.line, 2) << c[0];
    EXPECT_GT(e.column, 20) << c[0];  // the number's own column, not the SG_
    EXPECT_NE(e.reason.find("'Speed'"), std::string::npos) << e.reason;
    EXPECT_NE(e.reason.find(c[1]), std::string::npos) << e.reason;
    EXPECT_NE(e.reason.find("finite"), std::string::npos) << e.reason;
  }
}

TEST(Dbc, RefusesAPhysicalRangeADoubleCannotHold) {
  // 65535 * 1e308 is infinite: decode would give inf, encode would divide into garbage.
  rcs::ConfigError e = parse_error("BO_ 1 A: 8 X\n SG_ Speed : 0|16@1+ (1e308,0) [0|0] \"\" X\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(e.reason.find("'Speed'"), std::string::npos) << e.reason;
  EXPECT_NE(e.reason.find("physical range"), std::string::npos) << e.reason;
  // Signed: -2^15 * factor + offset overflows towards -inf.
  e = parse_error("BO_ 1 A: 8 X\n SG_ T : 0|16@1- (1e305,-1.7e308) [0|0] \"\" X\n");
  EXPECT_NE(e.reason.find("physical range"), std::string::npos) << e.reason;
  // A limit pair the wrong way round can never be met.
  e = parse_error("BO_ 1 A: 8 X\n SG_ T : 0|16@1+ (1,0) [10|5] \"\" X\n");
  EXPECT_NE(e.reason.find("minimum 10 is above its maximum 5"), std::string::npos) << e.reason;
  // Large but finite everywhere: accepted, and decode stays finite.
  auto dbc = parse_ok("BO_ 1 A: 8 X\n SG_ S : 0|64@1+ (1e280,-1e300) [0|0] \"\" X\n");
  Values v{};
  ASSERT_EQ(
      decode(*dbc, dbc->messages()[0], Frame{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, 8, v),
      CodecError::kNone);
  EXPECT_TRUE(std::isfinite(v[0].physical));
}

TEST(Codec, EncodeOfNonFiniteValuesClampsAndCounts) {
  auto dbc = parse_ok(
      "BO_ 1 A: 8 X\n SG_ U : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ S : 8|8@1- (1,0) [0|0] \"\" X\n"
      " SG_ B : 16|8@1+ (1e-300,0) [0|0] \"\" X\n");
  const DbcMessage& m = dbc->messages()[0];
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Frame data{};
  EncodeReport report;
  std::array<double, 3> values{inf, -inf, nan};
  ASSERT_EQ(encode(*dbc, m, values, data, report), CodecError::kNone);
  EXPECT_EQ(data[0], 0xFF);  // +inf: the largest raw value
  EXPECT_EQ(data[1], 0x80);  // -inf: the most negative
  EXPECT_EQ(data[2], 0x00);  // NaN: the offset, raw 0
  EXPECT_EQ(report.clamped_to_raw, 2);
  EXPECT_EQ(report.clamped_to_limits, 1);
  // 1e300 / 1e-300 is +inf in a double: clamped, never cast.
  report = {};
  values = {0.0, 0.0, 1e300};
  ASSERT_EQ(encode(*dbc, m, values, data, report), CodecError::kNone);
  EXPECT_EQ(data[2], 0xFF);
  EXPECT_EQ(report.clamped_to_raw, 1);
}

TEST(Dbc, ExceedingACapacityNamesIt) {
  std::string text;
  for (std::size_t i = 0; i <= kMaxMessages; ++i)  // 29-bit ids: more than 11 bits can number
    text +=
        "BO_ " + std::to_string(kDbcExtendedFlag + i + 1) + " M" + std::to_string(i) + ": 8 X\n";
  EXPECT_NE(parse_error(text).reason.find("kMaxMessages"), std::string::npos);
  text = "BO_ 1 M: 8 X\n";
  for (std::size_t i = 0; i <= kMaxSignalsPerMessage; ++i)
    text += " SG_ S" + std::to_string(i) + " : 0|1@1+ (1,0) [0|0] \"\" X\n";
  EXPECT_NE(parse_error(text).reason.find("kMaxSignalsPerMessage"), std::string::npos);
  text.clear();
  for (std::size_t m = 0; m * kMaxSignalsPerMessage <= kMaxSignals; ++m) {
    text += "BO_ " + std::to_string(m + 1) + " M" + std::to_string(m) + ": 8 X\n";
    for (std::size_t i = 0; i < kMaxSignalsPerMessage; ++i)
      text +=
          " SG_ S" + std::to_string(i) + " : " + std::to_string(i) + "|1@1+ (1,0) [0|0] \"\" X\n";
  }
  EXPECT_NE(parse_error(text).reason.find("kMaxSignals ("), std::string::npos);
  text = "BO_ 1 M: 8 X\n SG_ " + std::string(kMaxNameLength + 1, 'a') +
         " : 0|1@1+ (1,0) [0|0] \"\" X\n";
  EXPECT_NE(parse_error(text).reason.find("kMaxNameLength"), std::string::npos);
}

// A radar DBC like the Delphi ESR's (over 600 signals in over 64 messages) was refused by fixed
// capacities of 64 messages and 512 signals. The tables are now sized from the file at start-up;
// this one has 150 messages of 24 signals (3600) and 1500 value descriptions.
std::string generated_dbc(std::size_t messages, std::size_t signals_per_message) {
  std::string text = "VERSION \"\"\n\nBU_: RADAR HOST\n\n";
  for (std::size_t m = 0; m < messages; ++m) {
    text += "BO_ " + std::to_string(0x500 + m) + " Track_" + std::to_string(m) + ": 8 RADAR\n";
    // 24 signals of 2 bits (Intel, signed every other), factor 0.5, offset m.
    for (std::size_t i = 0; i < signals_per_message; ++i)
      text += " SG_ T" + std::to_string(m) + "_S" + std::to_string(i) + " : " +
              std::to_string(2 * i) + "|2@1" + (i % 2 == 0 ? "+" : "-") + " (0.5," +
              std::to_string(m) + ") [0|0] \"m\" HOST\n";
  }
  for (std::size_t m = 0; m < messages; ++m)
    text += "VAL_ " + std::to_string(0x500 + m) + " T" + std::to_string(m) +
            "_S0 0 \"zero\" 1 \"one\" 2 \"two\" 3 \"three\" 4 \"four\" 5 \"five\" 6 \"six\" "
            "7 \"seven\" 8 \"eight\" 9 \"nine\" ;\n";
  return text;
}

TEST(Dbc, ARadarSizedFileIsSizedFromTheFileAndCodesWithoutAllocating) {
  auto dbc = parse_ok(generated_dbc(150, 24));
  ASSERT_EQ(dbc->messages().size(), 150u);
  ASSERT_EQ(dbc->signals().size(), 3600u);
  const DbcMessage* last = dbc->find_message(0x500 + 149, false);
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->name.view(), "Track_149");
  EXPECT_EQ(dbc->value_text(dbc->signals_of(*last)[0], 9), "nine");
  // Known answers: raw 3 (unsigned) = 1.5 + 149; raw 0b11 signed = -1 -> -0.5 + 149.
  Values v{};
  ASSERT_EQ(decode(*dbc, *last, Frame{0xFF, 0, 0, 0, 0, 0, 0, 0}, 8, v), CodecError::kNone);
  EXPECT_DOUBLE_EQ(v[0].physical, 150.5);
  EXPECT_DOUBLE_EQ(v[1].physical, 148.5);
  EXPECT_DOUBLE_EQ(v[2].physical, 150.5);
  EXPECT_DOUBLE_EQ(v[4].physical, 149.0);
  std::array<double, kMaxSignalsPerMessage> values{};
  values.fill(1.0);
  Frame data{};
  std::uint64_t sink = 0;
  const std::uint64_t count = traverse::test::allocations_in_steady_state(5, 50, [&] {
    for (const DbcMessage& m : dbc->messages()) {
      EncodeReport report;
      encode(*dbc, m, values, data, report);
      const DbcMessage* found = nullptr;
      decode_frame(*dbc, m.id, m.extended, data, m.dlc, v, found);
      sink += static_cast<std::uint64_t>(v[0].raw) + report.clamped_to_raw;
    }
  });
  EXPECT_EQ(count, 0u);
  EXPECT_NE(sink, 0u);
  // The limits against absurd input leave room for files several times this size.
  EXPECT_GT(kMaxSignals, 16000u);
}

TEST(Codec, EncodeAndDecodeDoNotAllocate) {
  auto dbc = load("abs.dbc");
  Values v{};
  Frame data{};
  std::array<double, kMaxSignalsPerMessage> values{};
  values.fill(1.0);
  std::uint64_t sink = 0;
  const std::uint64_t count = traverse::test::allocations_in_steady_state(10, 200, [&] {
    for (const DbcMessage& m : dbc->messages()) {
      EncodeReport report;
      encode(*dbc, m, values, data, report);
      const DbcMessage* found = nullptr;
      decode_frame(*dbc, m.id, m.extended, data, m.dlc, v, found);
      sink += static_cast<std::uint64_t>(v[0].raw) + report.clamped_to_raw;
    }
    const DbcMessage* none = nullptr;
    sink += static_cast<std::uint64_t>(decode_frame(*dbc, 0x7FF, false, data, 8, v, none));
  });
  EXPECT_EQ(count, 0u);
  EXPECT_GT(sink, 0u);
}

}  // namespace
}  // namespace traverse::drivers::vehicle
