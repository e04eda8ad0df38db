// The can-utils candump log format (`candump -l`, read by canplayer), read and written without
// allocating: `(1436509052.249713) vcan0 044#2A366C2BBA`. Recorded CAN traces use it
// (DESIGN.md section 5); per-line parsing and formatting are cycle-safe (section 3).
// Supported: 3- and 8-digit ids, remote frames (`123#R`, `123#R4`), error frames
// (CAN_ERR_FLAG in an 8-digit id), CAN FD lines (`123##1DEADBEEF`, parsed as their own kind).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "drivers/can/can_frame.hpp"
#include "drivers/can/can_socket.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::can {

constexpr std::size_t kMaxFdDataLength = 64;
// Longest line accepted: the longest valid one (a 64-byte FD frame) is about 180 characters.
constexpr std::size_t kMaxCandumpLine = 256;

enum class CandumpKind : std::uint8_t { kData, kRemote, kError, kFd };

// Why a line was rejected. kEmpty is a blank line (readers skip it, it is not a rejection).
enum class CandumpError : std::uint8_t {
  kOk,
  kEmpty,
  kNoTimestamp,   // the line does not start with '('
  kBadTimestamp,  // not (seconds.fraction) with 1-9 fraction digits
  kNoInterface,   // nothing after the timestamp
  kBadInterface,  // longer than 15 characters
  kNoFrame,       // no frame after the interface
  kBadId,         // not 3 or 8 hex digits, 11-bit id > 0x7FF, or reserved flag bits
  kBadData,       // odd or non-hex digits, bad remote length, bad FD flags
  kTooLong,       // more than 8 data bytes (64 for FD)
  kTrailingText,  // anything but white space after the frame
  kLineTooLong,   // longer than kMaxCandumpLine (readers only)
};
constexpr std::size_t kCandumpErrorCount = static_cast<std::size_t>(CandumpError::kLineTooLong) + 1;
const char* to_string(CandumpError error);

struct CandumpRecord {
  rcs::Nanos timestamp = 0;  // the logged (wall-clock) time, in ns since the epoch
  std::array<char, kMaxInterfaceName> interface {};  // zero-padded
  std::uint8_t interface_length = 0;
  CandumpKind kind = CandumpKind::kData;
  std::uint32_t id = 0;       // without flag bits; for kError the error class bits
  bool extended = false;      // 29-bit id (8 digits); false for kError (always 8 digits)
  std::uint8_t length = 0;    // data bytes; for kRemote the requested length
  std::uint8_t fd_flags = 0;  // kFd only: CANFD_BRS (1) | CANFD_ESI (2) | ...
  std::array<std::uint8_t, kMaxFdDataLength> data{};

  std::string_view interface_name() const { return {interface.data(), interface_length}; }
  bool operator==(const CandumpRecord&) const = default;
};

// Allocation-free. On kOk `out` holds the line; otherwise `out` is unspecified. Trailing white
// space (including '\r') is ignored; '.' between data bytes is accepted, as can-utils does. A
// FD payload whose length is not a valid FD length is zero-padded to the next one (can-utils).
CandumpError parse_candump_line(std::string_view line, CandumpRecord& out);

// Allocation-free. Writes the line without a newline and returns its length; 0 when `out` is
// too small or the record is not valid. Six fraction digits unless the time has sub-microsecond
// parts (then nine), so parse -> format -> parse gives the same record.
std::size_t format_candump_line(const CandumpRecord& record, std::span<char> out);

// Between records and frames. record_to_frame is false for FD records.
bool record_to_frame(const CandumpRecord& record, CanFrame& out);
// False when the frame is not valid or the interface name is too long.
bool record_from_frame(const CanFrame& frame, std::string_view interface, rcs::Nanos timestamp,
                       CandumpRecord& out);

enum class CandumpReadStatus : std::uint8_t { kRecord, kRejected, kEnd, kIoError };

// Reads a candump log line by line. open() is start-up; next() never allocates.
class CandumpReader {
 public:
  CandumpReader() = default;
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  int open(const std::string& path);  // 0 or errno
  // Skips blank lines. kRejected: last_error() says why, line_number() where.
  CandumpReadStatus next(CandumpRecord& out);

  std::uint64_t line_number() const { return line_number_; }  // of the line last returned
  CandumpError last_error() const { return last_error_; }
  std::uint64_t records() const { return records_; }
  std::uint64_t blank_lines() const { return blank_lines_; }
  std::uint64_t rejected() const;
  std::uint64_t rejected(CandumpError reason) const {
    return rejected_[static_cast<std::size_t>(reason)];
  }

 private:
  // One line into line_ (truncated lines are flagged). False at the end of the file.
  bool read_line(std::size_t& length, bool& too_long);
  bool fill();

  int fd_ = -1;
  bool eof_ = false;
  bool io_error_ = false;
  std::array<char, 4096> buffer_{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::array<char, kMaxCandumpLine> line_{};
  std::uint64_t line_number_ = 0;
  CandumpError last_error_ = CandumpError::kOk;
  std::uint64_t records_ = 0;
  std::uint64_t blank_lines_ = 0;
  std::array<std::uint64_t, kCandumpErrorCount> rejected_{};
};

}  // namespace traverse::drivers::can
