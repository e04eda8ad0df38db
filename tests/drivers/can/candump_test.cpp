// The candump log format: known answers for every kind of line, rejection reasons, round trip
// parse -> format -> parse, the file reader's line numbers and counts, zero allocations.
// DESIGN.md section 5 (recorded CAN traces use the can-utils candump log format).
#include "drivers/can/candump.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::drivers::can {
namespace {

CandumpRecord parse_ok(std::string_view line) {
  CandumpRecord r;
  EXPECT_EQ(parse_candump_line(line, r), CandumpError::kOk) << line;
  return r;
}

std::string format(const CandumpRecord& r) {
  std::array<char, kMaxCandumpLine> buffer{};
  const std::size_t n = format_candump_line(r, buffer);
  return std::string(buffer.data(), n);
}

TEST(Candump, ParsesAStandardDataFrame) {
  const CandumpRecord r = parse_ok("(1436509052.249713) vcan0 044#2A366C2BBA");
  EXPECT_EQ(r.timestamp, 1436509052'249713000LL);
  EXPECT_EQ(r.interface_name(), "vcan0");
  EXPECT_EQ(r.kind, CandumpKind::kData);
  EXPECT_EQ(r.id, 0x044U);
  EXPECT_FALSE(r.extended);
  ASSERT_EQ(r.length, 5);
  EXPECT_EQ(r.data[0], 0x2A);
  EXPECT_EQ(r.data[4], 0xBA);
  EXPECT_EQ(format(r), "(1436509052.249713) vcan0 044#2A366C2BBA");
}

TEST(Candump, ParsesExtendedRemoteErrorAndFdFrames) {
  CandumpRecord r = parse_ok("(0000000001.000001) can1 18FEF100#0102030405060708");
  EXPECT_TRUE(r.extended);
  EXPECT_EQ(r.id, 0x18FEF100U);
  EXPECT_EQ(r.length, 8);
  EXPECT_EQ(r.timestamp, 1'000'001'000LL);

  r = parse_ok("(1.5) can0 00000123#");  // 8 digits: extended even when the value is small
  EXPECT_TRUE(r.extended);
  EXPECT_EQ(r.id, 0x123U);
  EXPECT_EQ(r.length, 0);
  EXPECT_EQ(r.timestamp, 1'500'000'000LL);

  r = parse_ok("(1.000000) can0 123#R");
  EXPECT_EQ(r.kind, CandumpKind::kRemote);
  EXPECT_EQ(r.length, 0);
  r = parse_ok("(1.000000) can0 123#R4");
  EXPECT_EQ(r.kind, CandumpKind::kRemote);
  EXPECT_EQ(r.length, 4);

  r = parse_ok("(1.000000) can0 20000040#0000000000000000");
  EXPECT_EQ(r.kind, CandumpKind::kError);
  EXPECT_EQ(r.id, 0x40U);  // CAN_ERR_BUSOFF
  EXPECT_FALSE(r.extended);
  CanFrame f;
  ASSERT_TRUE(record_to_frame(r, f));
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.dlc, 8);

  r = parse_ok("(1.000000) can0 123##1DE.AD.BE.EF");
  EXPECT_EQ(r.kind, CandumpKind::kFd);
  EXPECT_EQ(r.fd_flags, 1);
  EXPECT_EQ(r.length, 4);
  EXPECT_EQ(r.data[3], 0xEF);
  EXPECT_FALSE(record_to_frame(r, f));

  r = parse_ok("(1.000000) can0 123##0" + std::string(18, 'A'));  // 9 bytes: padded to 12
  EXPECT_EQ(r.length, 12);
  EXPECT_EQ(r.data[8], 0xAA);
  EXPECT_EQ(r.data[9], 0);
  r = parse_ok("(1.000000) can0 1FFFFFFF##3" + std::string(128, 'f'));
  EXPECT_EQ(r.length, 64);
  EXPECT_EQ(r.data[63], 0xFF);
}

TEST(Candump, RejectsMalformedLinesWithTheReason) {
  const std::vector<std::pair<std::string, CandumpError>> cases = {
      {"", CandumpError::kEmpty},
      {"   \r", CandumpError::kEmpty},
      {"1436509052.249713 vcan0 044#00", CandumpError::kNoTimestamp},
      {"(1436509052.249713 vcan0 044#00", CandumpError::kBadTimestamp},
      {"(1436509052) vcan0 044#00", CandumpError::kBadTimestamp},
      {"(.5) vcan0 044#00", CandumpError::kBadTimestamp},
      {"(1.1234567890) vcan0 044#00", CandumpError::kBadTimestamp},
      {"(99999999999999.0) vcan0 044#00", CandumpError::kBadTimestamp},
      {"(1.0)vcan0 044#00", CandumpError::kBadTimestamp},
      {"(1.0)", CandumpError::kNoInterface},
      {"(1.0) averyveryverylongname 044#00", CandumpError::kBadInterface},
      {"(1.0) vcan0", CandumpError::kNoFrame},
      {"(1.0) vcan0 44#00", CandumpError::kBadId},
      {"(1.0) vcan0 0444#00", CandumpError::kBadId},
      {"(1.0) vcan0 0G4#00", CandumpError::kBadId},
      {"(1.0) vcan0 800#00", CandumpError::kBadId},
      {"(1.0) vcan0 40000123#00", CandumpError::kBadId},
      {"(1.0) vcan0 A0000001#00", CandumpError::kBadId},
      {"(1.0) vcan0 044", CandumpError::kBadId},
      {"(1.0) vcan0 044#2A3", CandumpError::kBadData},
      {"(1.0) vcan0 044#ZZ", CandumpError::kBadData},
      {"(1.0) vcan0 044#R9", CandumpError::kBadData},
      {"(1.0) vcan0 044#R44", CandumpError::kBadData},
      {"(1.0) vcan0 20000004#R", CandumpError::kBadData},
      {"(1.0) vcan0 044#1122334455667788_9", CandumpError::kBadData},
      {"(1.0) vcan0 044##", CandumpError::kBadData},
      {"(1.0) vcan0 044##X00", CandumpError::kBadData},
      {"(1.0) vcan0 20000004##100", CandumpError::kBadId},
      {"(1.0) vcan0 044#112233445566778899", CandumpError::kTooLong},
      {"(1.0) vcan0 044##0" + std::string(130, '0'), CandumpError::kTooLong},
      {"(1.0) vcan0 044#00 extra", CandumpError::kTrailingText},
  };
  for (const auto& [line, expected] : cases) {
    CandumpRecord r;
    EXPECT_EQ(parse_candump_line(line, r), expected)
        << "'" << line << "' gave " << to_string(parse_candump_line(line, r));
  }
}

TEST(Candump, FormatRejectsWhatCannotBeWritten) {
  CandumpRecord r = parse_ok("(1.000000) can0 123#11");
  std::array<char, 10> small{};
  EXPECT_EQ(format_candump_line(r, small), 0U);
  r.id = 0x800;
  EXPECT_EQ(format(r), "");
  r = parse_ok("(1.000000) can0 123##1");
  r.length = 9;  // not an FD length
  EXPECT_EQ(format(r), "");
  r = parse_ok("(1.000000) can0 123#");
  r.timestamp = -1;
  EXPECT_EQ(format(r), "");
  r = parse_ok("(1.123456789) can0 123#");  // sub-microsecond time keeps nine digits
  EXPECT_EQ(format(r), "(0000000001.123456789) can0 123#");
}

TEST(Candump, RecordsFromFramesFormatLikeCandump) {
  const std::uint8_t data[] = {0x11, 0x22};
  CandumpRecord r;
  ASSERT_TRUE(record_from_frame(make_extended_frame(0xABC, data, 2), "can0", 5'000'000, r));
  EXPECT_EQ(format(r), "(0000000000.005000) can0 00000ABC#1122");
  CanFrame e;
  e.error = true;
  e.id = 0x4;
  e.dlc = 8;
  e.data[1] = 0x10;
  ASSERT_TRUE(record_from_frame(e, "can0", 0, r));
  EXPECT_EQ(format(r), "(0000000000.000000) can0 20000004#0010000000000000");
  CanFrame remote = make_standard_frame(0x7FF, nullptr, 3);
  remote.rtr = true;
  ASSERT_TRUE(record_from_frame(remote, "can0", 0, r));
  EXPECT_EQ(format(r), "(0000000000.000000) can0 7FF#R3");
  EXPECT_FALSE(record_from_frame(remote, "", 0, r));
}

// Every kind of line, with malformed ones at known line numbers.
const char* const kLog =
    "(1436509052.249713) vcan0 044#2A366C2BBA\n"
    "(1436509052.250000) vcan0 18FEF100#0102030405060708\n"
    "\n"
    "(1436509052.251000) vcan0 123#R\n"
    "(1436509052.252000) vcan0 123#R4\r\n"
    "(1436509052.253000) can1 20000004#0010000000000000\n"
    "(1436509052.254000) can1 20000040#0000000000000000\n"
    "(1436509052.255000) can1 456##1DEADBEEF\n"
    "(1436509052.256000) can1 00000456##0112233445566778899AABBCCDDEEFF00\n"
    "1436509052.257000 vcan0 044#00\n"                    // 10: no timestamp
    "(1436509052.258000) vcan0 4#00\n"                    // 11: bad id
    "(1436509052.259000) vcan0 044#0\n"                   // 12: bad data
    "(1436509052.260000) vcan0 044#001122334455667788\n"  // 13: too long
    "(1436509052.261000) vcan0 044#00 T\n"                // 14: trailing text
    "(1436509052.262000) vcan0 7FF#\n"
    "(1436509052.263000) vcan0 044#11.22.33";  // 16: no final newline

TEST(CandumpReader, ReadsALogWithLineNumbersAndCountsByReason) {
  const test::TempDir dir;
  const std::string path = dir.write("trace.log", kLog);
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), 0);
  std::vector<CandumpRecord> records;
  std::vector<std::pair<std::uint64_t, CandumpError>> rejected;
  CandumpRecord r;
  for (;;) {
    const CandumpReadStatus s = reader.next(r);
    if (s == CandumpReadStatus::kEnd)
      break;
    ASSERT_NE(s, CandumpReadStatus::kIoError);
    if (s == CandumpReadStatus::kRecord)
      records.push_back(r);
    else
      rejected.emplace_back(reader.line_number(), reader.last_error());
  }
  EXPECT_EQ(records.size(), 10U);
  EXPECT_EQ(reader.records(), 10U);
  EXPECT_EQ(reader.blank_lines(), 1U);
  EXPECT_EQ(reader.rejected(), 5U);
  EXPECT_EQ(reader.line_number(), 16U);
  const std::vector<std::pair<std::uint64_t, CandumpError>> expected = {
      {10, CandumpError::kNoTimestamp},
      {11, CandumpError::kBadId},
      {12, CandumpError::kBadData},
      {13, CandumpError::kTooLong},
      {14, CandumpError::kTrailingText}};
  EXPECT_EQ(rejected, expected);
  EXPECT_EQ(reader.rejected(CandumpError::kBadId), 1U);
  EXPECT_EQ(reader.rejected(CandumpError::kLineTooLong), 0U);

  const std::vector<CandumpKind> kinds = {
      CandumpKind::kData,  CandumpKind::kData,  CandumpKind::kRemote, CandumpKind::kRemote,
      CandumpKind::kError, CandumpKind::kError, CandumpKind::kFd,     CandumpKind::kFd,
      CandumpKind::kData,  CandumpKind::kData};
  for (std::size_t i = 0; i < records.size(); ++i)
    EXPECT_EQ(records[i].kind, kinds[i]) << i;
  EXPECT_EQ(records[7].length, 16);
  EXPECT_TRUE(records[7].extended);
  EXPECT_EQ(records[9].length, 3);

  // Round trip: parse -> format -> parse gives identical records.
  for (const CandumpRecord& original : records) {
    const std::string line = format(original);
    ASSERT_FALSE(line.empty());
    CandumpRecord again;
    ASSERT_EQ(parse_candump_line(line, again), CandumpError::kOk) << line;
    EXPECT_EQ(again, original) << line;
  }
  EXPECT_EQ(format(records[0]), "(1436509052.249713) vcan0 044#2A366C2BBA");
  EXPECT_EQ(format(records[8]), "(1436509052.262000) vcan0 7FF#");
}

TEST(CandumpReader, OverlongLinesAreRejectedAndReadingContinues) {
  const test::TempDir dir;
  const std::string path =
      dir.write("long.log", "(1.0) can0 044#" + std::string(400, '0') + "\n(2.0) can0 044#01\n");
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), 0);
  CandumpRecord r;
  EXPECT_EQ(reader.next(r), CandumpReadStatus::kRejected);
  EXPECT_EQ(reader.last_error(), CandumpError::kLineTooLong);
  EXPECT_EQ(reader.next(r), CandumpReadStatus::kRecord);
  EXPECT_EQ(reader.line_number(), 2U);
  EXPECT_EQ(r.data[0], 1);
  EXPECT_EQ(reader.next(r), CandumpReadStatus::kEnd);
  CandumpReader missing;
  EXPECT_EQ(missing.open((dir.path() / "none.log").string()), ENOENT);
}

TEST(Candump, ParseFormatAndReadDoNotAllocate) {
  const std::string_view lines[] = {"(1436509052.249713) vcan0 044#2A366C2BBA",
                                    "(1.000000) can0 123#R4",
                                    "(1.000000) can0 20000040#0000000000000000",
                                    "(1.000000) can0 123##1DEADBEEF", "(1.0) vcan0 044#2A3"};
  std::array<char, kMaxCandumpLine> buffer{};
  CandumpRecord r;
  std::size_t total = 0;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(2, 100,
                                                        [&] {
                                                          for (std::string_view l : lines) {
                                                            parse_candump_line(l, r);
                                                            total += format_candump_line(r, buffer);
                                                          }
                                                        }),
            0U);
  EXPECT_GT(total, 0U);

  const test::TempDir dir;
  std::string log;
  for (int i = 0; i < 500; ++i)
    log += std::string(kLog) + "\n";
  const std::string path = dir.write("big.log", log);
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), 0);
  const auto allocations =
      traverse::test::allocations_in_steady_state(10, 5000, [&] { reader.next(r); });
  EXPECT_EQ(allocations, 0U);
  EXPECT_GT(reader.records(), 3000U);
}

}  // namespace
}  // namespace traverse::drivers::can
