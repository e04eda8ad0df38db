// The can decode command: a candump log (read by drivers/can/candump) decoded with a DBC.
#include "tools/can_decode_command.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>

#include "drivers/can/candump.hpp"
#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::drivers::vehicle {

namespace {

// The log's own timestamp, seconds with microseconds, as candump writes it.
void write_time(std::ostream& out, rcs::Nanos t) {
  char text[32];
  const long long micros = static_cast<long long>(t / 1000);
  std::snprintf(text, sizeof text, "%lld.%06lld", micros / 1000000, micros % 1000000);
  out << text;
}

// Shortest text that reads back as the same double. The DBC parser keeps every physical value
// finite; should one not be, JSON has no nan or inf, so it is written as null.
void write_number(std::ostream& out, double value) {
  if (!std::isfinite(value)) {
    out << "null";
    return;
  }
  std::array<char, 32> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  out.write(text.data(), result.ptr - text.data());
}

void write_json_string(std::ostream& out, std::string_view s) {
  out << '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      const char* hex = "0123456789abcdef";
      out << "\\u00" << hex[(c >> 4) & 0xF] << hex[c & 0xF];
    } else {
      out << c;
    }
  }
  out << '"';
}

void write_id(std::ostream& out, std::uint32_t id, bool extended) {
  std::array<char, 12> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), id, 16);
  out << "0x";
  const std::ptrdiff_t digits = result.ptr - text.data();
  for (std::ptrdiff_t pad = digits; pad < (extended ? 8 : 3); ++pad)
    out << '0';
  for (char* c = text.data(); c < result.ptr; ++c)
    out << static_cast<char>(*c >= 'a' ? *c - 'a' + 'A' : *c);
}

}  // namespace

void write_decoded_signals(std::ostream& out, const Dbc& dbc, const DbcMessage& message,
                           std::span<const DecodedSignal> values) {
  const std::span<const DbcSignal> signals = dbc.signals_of(message);
  out << "  " << message.name.view();
  for (std::size_t i = 0; i < signals.size() && i < values.size(); ++i) {
    if (!values[i].present)
      continue;
    out << "  " << signals[i].name.view() << '=';
    write_number(out, values[i].physical);
    if (signals[i].unit.size > 0)
      out << ' ' << signals[i].unit.view();
    const std::string_view text = dbc.value_text(signals[i], values[i].raw);
    if (!text.empty())
      out << " (" << text << ')';
  }
}

void DbcFrameAnnotator::annotate(const can::CanFrame& frame, std::ostream& out) {
  if (frame.rtr || frame.error)
    return;
  const DbcMessage* message = nullptr;
  const CodecError result =
      decode_frame(dbc_, frame.id, frame.extended, frame.data, frame.dlc, values_, message);
  if (result == CodecError::kNone) {
    write_decoded_signals(out, dbc_, *message, values_);
  } else {
    out << "  (" << to_string(result) << ")";
  }
}

bool parse_can_decode_arguments(std::span<const std::string_view> args, CanDecodeOptions& options,
                                std::string& error) {
  CanDecodeOptions parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") {
      parsed.json = true;
    } else if (args[i] == "--dbc") {
      if (i + 1 >= args.size()) {
        error = "--dbc needs a file";
        return false;
      }
      parsed.dbc_path = std::string(args[++i]);
    } else if (!args[i].empty() && args[i].front() == '-') {
      error = "unknown option " + std::string(args[i]);
      return false;
    } else if (parsed.log_path.empty()) {
      parsed.log_path = std::string(args[i]);
    } else {
      error = "more than one log file given";
      return false;
    }
  }
  if (parsed.dbc_path.empty() || parsed.log_path.empty()) {
    error = "usage: can decode --dbc FILE LOG [--json]";
    return false;
  }
  options = parsed;
  return true;
}

int run_can_decode(const CanDecodeOptions& options, std::ostream& out, std::ostream& err) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  if (!dbc->load_file(options.dbc_path, error)) {
    err << error.to_string() << "\n";
    return 1;
  }
  can::CandumpReader log;
  if (const int e = log.open(options.log_path); e != 0) {
    err << options.log_path << ": cannot read the log (" << std::strerror(e) << ")\n";
    return 1;
  }
  std::array<DecodedSignal, kMaxSignalsPerMessage> values{};
  std::map<std::uint64_t, std::uint64_t> unknown;  // (extended, id) -> frames
  std::uint64_t decoded = 0;
  std::uint64_t unknown_frames = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t malformed = 0;
  std::uint64_t unsupported = 0;
  can::CandumpRecord frame;
  for (;;) {
    const can::CandumpReadStatus status = log.next(frame);
    if (status == can::CandumpReadStatus::kEnd)
      break;
    if (status == can::CandumpReadStatus::kIoError) {
      err << options.log_path << ":" << log.line_number() << ": read error\n";
      return 1;
    }
    if (status == can::CandumpReadStatus::kRejected) {
      ++malformed;
      err << options.log_path << ":" << log.line_number()
          << ": not a candump log line: " << can::to_string(log.last_error()) << "\n";
      continue;
    }
    if (frame.kind != can::CandumpKind::kData) {
      ++unsupported;
      continue;
    }
    std::array<std::uint8_t, 8> data{};
    std::copy_n(frame.data.begin(), frame.length, data.begin());
    const DbcMessage* message = nullptr;
    const CodecError result =
        decode_frame(*dbc, frame.id, frame.extended, data, frame.length, values, message);
    if (result == CodecError::kUnknownId) {
      ++unknown_frames;
      ++unknown[(frame.extended ? (1ull << 32) : 0ull) | frame.id];
      continue;
    }
    if (result != CodecError::kNone) {
      ++wrong_length;
      err << options.log_path << ":" << log.line_number() << ": " << message->name.view() << " has "
          << static_cast<int>(frame.length) << " bytes, the DBC says "
          << static_cast<int>(message->dlc) << "\n";
      continue;
    }
    ++decoded;
    const std::span<const DbcSignal> signals = dbc->signals_of(*message);
    if (options.json) {
      out << "{\"t\":";
      write_time(out, frame.timestamp);
      out << ",\"id\":" << frame.id;
      if (frame.extended)
        out << ",\"extended\":true";
      out << ",\"message\":";
      write_json_string(out, message->name.view());
      out << ",\"signals\":{";
      bool first = true;
      for (std::size_t i = 0; i < signals.size(); ++i) {
        if (!values[i].present)
          continue;
        out << (first ? "" : ",");
        first = false;
        write_json_string(out, signals[i].name.view());
        out << ':';
        write_number(out, values[i].physical);
      }
      out << "}}\n";
    } else {
      write_time(out, frame.timestamp);
      out << "  ";
      write_id(out, frame.id, frame.extended);
      write_decoded_signals(out, *dbc, *message, values);
      out << "\n";
    }
  }
  err << decoded << " frames decoded, " << unknown_frames << " with unknown id, " << wrong_length
      << " of wrong length, " << malformed << " malformed lines, " << unsupported
      << " remote, error or CAN FD frames skipped\n";
  for (const auto& [key, count] : unknown) {
    err << "unknown id ";
    write_id(err, static_cast<std::uint32_t>(key & 0xFFFFFFFFu), (key >> 32) != 0);
    err << ": " << count << " frames\n";
  }
  return 0;
}

}  // namespace traverse::drivers::vehicle
