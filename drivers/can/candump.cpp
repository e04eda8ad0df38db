// candump log lines, parsed and formatted without allocating (DESIGN.md section 5).
#include "drivers/can/candump.hpp"

#include "firmware_like/rcs/ascii.hpp"

#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>

namespace traverse::drivers::can {

namespace {

constexpr std::array<std::uint8_t, 16> kFdLengths = {0, 1,  2,  3,  4,  5,  6,  7,
                                                     8, 12, 16, 20, 24, 32, 48, 64};
constexpr std::int64_t kMaxSeconds = 9'000'000'000LL;  // keeps seconds * 1e9 inside int64
constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  return rcs::hex_digit_value(c);
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::uint8_t fd_length_at_least(std::size_t n) {
  for (std::uint8_t len : kFdLengths) {
    if (len >= n)
      return len;
  }
  return 0;
}

bool is_fd_length(std::size_t n) {
  return std::find(kFdLengths.begin(), kFdLengths.end(), n) != kFdLengths.end();
}

// Hex byte pairs with optional '.' between bytes, into data; returns the error or kOk.
CandumpError parse_data(std::string_view text, std::size_t max_bytes, std::uint8_t* data,
                        std::size_t& count) {
  count = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= text.size())
      return CandumpError::kBadData;
    const int hi = hex_value(text[i]);
    const int lo = hex_value(text[i + 1]);
    if (hi < 0 || lo < 0)
      return CandumpError::kBadData;
    if (count == max_bytes)
      return CandumpError::kTooLong;
    data[count++] = static_cast<std::uint8_t>(hi * 16 + lo);
    i += 2;
  }
  return CandumpError::kOk;
}

CandumpError parse_frame(std::string_view text, CandumpRecord& out) {
  const std::size_t hash = text.find('#');
  if (hash != 3 && hash != 8)
    return CandumpError::kBadId;
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0)
      return CandumpError::kBadId;
    value = (value << 4U) | static_cast<std::uint32_t>(v);
  }
  bool error = false;
  if (hash == 3) {
    if (value > kStandardIdMask)
      return CandumpError::kBadId;
  } else if ((value & kErrFlag) != 0) {
    if ((value & (kEffFlag | kRtrFlag)) != 0)
      return CandumpError::kBadId;
    error = true;
    value &= kErrorClassMask;
  } else if (value > kExtendedIdMask) {
    return CandumpError::kBadId;
  }
  out.id = value;
  out.extended = hash == 8 && !error;
  std::string_view rest = text.substr(hash + 1);

  if (!rest.empty() && rest.front() == '#') {  // CAN FD: flags nibble, then up to 64 bytes
    if (error)
      return CandumpError::kBadId;
    if (rest.size() < 2)
      return CandumpError::kBadData;
    const int flags = hex_value(rest[1]);
    if (flags < 0)
      return CandumpError::kBadData;
    std::size_t count = 0;
    const CandumpError e = parse_data(rest.substr(2), kMaxFdDataLength, out.data.data(), count);
    if (e != CandumpError::kOk)
      return e;
    out.kind = CandumpKind::kFd;
    out.fd_flags = static_cast<std::uint8_t>(flags);
    out.length = fd_length_at_least(count);
    return CandumpError::kOk;
  }
  if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    if (error)
      return CandumpError::kBadData;
    out.kind = CandumpKind::kRemote;
    if (rest.size() == 1)
      return CandumpError::kOk;
    if (rest.size() > 2 || rest[1] < '0' || rest[1] > '8')
      return CandumpError::kBadData;
    out.length = static_cast<std::uint8_t>(rest[1] - '0');
    return CandumpError::kOk;
  }
  std::size_t count = 0;
  const CandumpError e = parse_data(rest, kMaxDataLength, out.data.data(), count);
  if (e != CandumpError::kOk)
    return e;
  out.kind = error ? CandumpKind::kError : CandumpKind::kData;
  out.length = static_cast<std::uint8_t>(count);
  return CandumpError::kOk;
}

// Appends to a fixed buffer; `ok` turns false once anything did not fit.
struct Writer {
  std::span<char> out;
  std::size_t size = 0;
  bool ok = true;

  void put(char c) {
    if (size < out.size())
      out[size++] = c;
    else
      ok = false;
  }
  void put(std::string_view s) {
    for (char c : s)
      put(c);
  }
  void hex(std::uint64_t value, int digits) {
    for (int i = digits - 1; i >= 0; --i)
      put(kHex[(value >> (4 * i)) & 0xFU]);
  }
  void decimal(std::uint64_t value, int min_digits) {
    std::array<char, 24> digits{};
    int n = 0;
    do {
      digits[static_cast<std::size_t>(n++)] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value != 0);
    for (int i = n; i < min_digits; ++i)
      put('0');
    while (n > 0)
      put(digits[static_cast<std::size_t>(--n)]);
  }
};

}  // namespace

const char* to_string(CandumpError error) {
  switch (error) {
    case CandumpError::kOk:
      return "ok";
    case CandumpError::kEmpty:
      return "empty line";
    case CandumpError::kNoTimestamp:
      return "no timestamp";
    case CandumpError::kBadTimestamp:
      return "bad timestamp";
    case CandumpError::kNoInterface:
      return "no interface";
    case CandumpError::kBadInterface:
      return "bad interface name";
    case CandumpError::kNoFrame:
      return "no frame";
    case CandumpError::kBadId:
      return "bad id";
    case CandumpError::kBadData:
      return "bad data";
    case CandumpError::kTooLong:
      return "too many data bytes";
    case CandumpError::kTrailingText:
      return "trailing text";
    case CandumpError::kLineTooLong:
      return "line too long";
  }
  return "unknown";
}

CandumpError parse_candump_line(std::string_view line, CandumpRecord& out) {
  out = CandumpRecord{};
  while (!line.empty() && is_space(line.back()))
    line.remove_suffix(1);
  std::size_t i = 0;
  while (i < line.size() && is_space(line[i]))
    ++i;
  if (i == line.size())
    return CandumpError::kEmpty;
  if (line[i] != '(')
    return CandumpError::kNoTimestamp;
  ++i;

  // (seconds.fraction)
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i, ++digits) {
    seconds = seconds * 10 + (line[i] - '0');
    if (seconds > kMaxSeconds)
      return CandumpError::kBadTimestamp;
  }
  if (digits == 0 || i >= line.size() || line[i] != '.')
    return CandumpError::kBadTimestamp;
  ++i;
  std::int64_t fraction = 0;
  digits = 0;
  for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i, ++digits) {
    if (digits == 9)
      return CandumpError::kBadTimestamp;
    fraction = fraction * 10 + (line[i] - '0');
  }
  if (digits == 0 || i >= line.size() || line[i] != ')')
    return CandumpError::kBadTimestamp;
  ++i;
  for (std::size_t d = digits; d < 9; ++d)
    fraction *= 10;
  out.timestamp = seconds * rcs::kNanosPerSecond + fraction;

  // Interface
  if (i < line.size() && !is_space(line[i]))
    return CandumpError::kBadTimestamp;
  while (i < line.size() && is_space(line[i]))
    ++i;
  if (i == line.size())
    return CandumpError::kNoInterface;
  const std::size_t name_begin = i;
  while (i < line.size() && !is_space(line[i]))
    ++i;
  const std::size_t name_length = i - name_begin;
  if (name_length >= kMaxInterfaceName)
    return CandumpError::kBadInterface;
  std::copy_n(line.data() + name_begin, name_length, out.interface.begin());
  out.interface_length = static_cast<std::uint8_t>(name_length);

  // Frame
  while (i < line.size() && is_space(line[i]))
    ++i;
  if (i == line.size())
    return CandumpError::kNoFrame;
  const std::size_t frame_begin = i;
  while (i < line.size() && !is_space(line[i]))
    ++i;
  const std::string_view frame = line.substr(frame_begin, i - frame_begin);
  if (i != line.size())
    return CandumpError::kTrailingText;
  return parse_frame(frame, out);
}

std::size_t format_candump_line(const CandumpRecord& r, std::span<char> out) {
  if (r.timestamp < 0 || r.interface_length == 0 || r.interface_length >= kMaxInterfaceName)
    return 0;
  switch (r.kind) {
    case CandumpKind::kData:
    case CandumpKind::kRemote:
      if (r.length > kMaxDataLength || r.id > (r.extended ? kExtendedIdMask : kStandardIdMask))
        return 0;
      break;
    case CandumpKind::kError:
      if (r.length > kMaxDataLength || r.id > kErrorClassMask)
        return 0;
      break;
    case CandumpKind::kFd:
      if (!is_fd_length(r.length) || r.fd_flags > 0xF ||
          r.id > (r.extended ? kExtendedIdMask : kStandardIdMask))
        return 0;
      break;
  }
  Writer w{out};
  const auto ts = static_cast<std::uint64_t>(r.timestamp);
  const std::uint64_t nanos = ts % 1'000'000'000U;
  w.put('(');
  w.decimal(ts / 1'000'000'000U, 10);
  w.put('.');
  if (nanos % 1000 == 0)
    w.decimal(nanos / 1000, 6);
  else
    w.decimal(nanos, 9);
  w.put(") ");
  w.put(r.interface_name());
  w.put(' ');
  if (r.kind == CandumpKind::kError)
    w.hex(kErrFlag | r.id, 8);
  else if (r.extended)
    w.hex(r.id, 8);
  else
    w.hex(r.id, 3);
  w.put('#');
  if (r.kind == CandumpKind::kRemote) {
    w.put('R');
    if (r.length > 0)
      w.put(static_cast<char>('0' + r.length));
  } else {
    if (r.kind == CandumpKind::kFd) {
      w.put('#');
      w.hex(r.fd_flags, 1);
    }
    for (std::size_t b = 0; b < r.length; ++b)
      w.hex(r.data[b], 2);
  }
  return w.ok ? w.size : 0;
}

bool record_to_frame(const CandumpRecord& r, CanFrame& out) {
  out = CanFrame{};
  if (r.kind == CandumpKind::kFd || r.length > kMaxDataLength)
    return false;
  out.id = r.id;
  out.extended = r.extended;
  out.rtr = r.kind == CandumpKind::kRemote;
  out.error = r.kind == CandumpKind::kError;
  out.dlc = r.length;
  out.timestamp = r.timestamp;
  if (!out.rtr)
    std::copy_n(r.data.begin(), r.length, out.data.begin());
  return is_valid(out);
}

bool record_from_frame(const CanFrame& frame, std::string_view interface, rcs::Nanos timestamp,
                       CandumpRecord& out) {
  out = CandumpRecord{};
  if (!is_valid(frame) || interface.empty() || interface.size() >= kMaxInterfaceName)
    return false;
  out.timestamp = timestamp;
  std::copy(interface.begin(), interface.end(), out.interface.begin());
  out.interface_length = static_cast<std::uint8_t>(interface.size());
  out.kind =
      frame.error ? CandumpKind::kError : (frame.rtr ? CandumpKind::kRemote : CandumpKind::kData);
  out.id = frame.id;
  out.extended = frame.extended && !frame.error;
  out.length = frame.dlc;
  if (!frame.rtr)
    std::copy_n(frame.data.begin(), frame.dlc, out.data.begin());
  return true;
}

CandumpReader::~CandumpReader() {
  if (fd_ >= 0)
    ::close(fd_);
}

int CandumpReader::open(const std::string& path) {
  if (fd_ >= 0)
    ::close(fd_);
  eof_ = false;
  io_error_ = false;
  begin_ = end_ = 0;
  line_number_ = records_ = blank_lines_ = 0;
  last_error_ = CandumpError::kOk;
  rejected_.fill(0);
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  return fd_ < 0 ? errno : 0;
}

std::uint64_t CandumpReader::rejected() const {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < kCandumpErrorCount; ++i) {
    if (i != static_cast<std::size_t>(CandumpError::kOk) &&
        i != static_cast<std::size_t>(CandumpError::kEmpty))
      total += rejected_[i];
  }
  return total;
}

bool CandumpReader::fill() {
  if (eof_ || io_error_ || fd_ < 0)
    return false;
  for (;;) {
    const ssize_t n = ::read(fd_, buffer_.data(), buffer_.size());
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0)
      io_error_ = true;
    if (n <= 0) {
      eof_ = true;
      return false;
    }
    begin_ = 0;
    end_ = static_cast<std::size_t>(n);
    return true;
  }
}

bool CandumpReader::read_line(std::size_t& length, bool& too_long) {
  length = 0;
  too_long = false;
  bool any = false;
  for (;;) {
    if (begin_ == end_ && !fill())
      return any;
    any = true;
    const char c = buffer_[begin_++];
    if (c == '\n')
      return true;
    if (length < line_.size())
      line_[length++] = c;
    else
      too_long = true;
  }
}

CandumpReadStatus CandumpReader::next(CandumpRecord& out) {
  for (;;) {
    std::size_t length = 0;
    bool too_long = false;
    if (!read_line(length, too_long))
      return io_error_ ? CandumpReadStatus::kIoError : CandumpReadStatus::kEnd;
    ++line_number_;
    last_error_ = too_long ? CandumpError::kLineTooLong
                           : parse_candump_line(std::string_view(line_.data(), length), out);
    if (last_error_ == CandumpError::kEmpty) {
      ++blank_lines_;
      continue;
    }
    if (last_error_ == CandumpError::kOk) {
      ++records_;
      return CandumpReadStatus::kRecord;
    }
    ++rejected_[static_cast<std::size_t>(last_error_)];
    return CandumpReadStatus::kRejected;
  }
}

}  // namespace traverse::drivers::can
