#include "tools/nmea_command.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>

#include "drivers/serial/nmea.hpp"

namespace traverse::drivers::gps {
namespace {

bool parse_date(const std::string& s, CivilDate& out) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (s.size() != 10 || std::sscanf(s.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) != 3)
    return false;
  if (m < 1 || m > 12 || d < 1 || d > 31)
    return false;
  out = {y, m, d};
  return true;
}

std::string number(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void print_json(const GpsFix& f, std::ostream& out) {
  std::string line = "{";
  auto key = [&](const char* k, const std::string& v) {
    if (line.size() > 1)
      line += ',';
    line += '"';
    line += k;
    line += "\":";
    line += v;
  };
  if (f.has_time) {
    // Appended piecewise: GCC 12 at -O3 warns falsely (-Wrestrict) on "\"" + str + "\"".
    std::string quoted(1, '"');
    quoted += format_iso8601_ms(f.time_ms);
    quoted += '"';
    key("time", quoted);
  }
  if (f.has_position) {
    key("lat", number(f.lat_deg, 9));
    key("lon", number(f.lon_deg, 9));
  }
  if (f.has_alt_msl)
    key("alt_msl", number(f.alt_msl_m, 3));
  if (f.has_mode)
    key("mode", std::to_string(f.mode));
  if (f.has_quality)
    key("quality", std::to_string(f.quality));
  if (f.has_sats)
    key("sats", std::to_string(f.sats));
  if (f.has_hdop)
    key("hdop", number(f.hdop, 2));
  if (f.has_speed)
    key("speed_mps", number(f.speed_mps, 3));
  if (f.has_course)
    key("course_deg", number(f.course_deg, 2));
  out << line << "}\n";
}

void print_row(const GpsFix& f, std::ostream& out) {
  char buf[256];
  const std::string time = f.has_time ? format_iso8601_ms(f.time_ms) : "-";
  const std::string lat = f.has_position ? number(f.lat_deg, 9) : "-";
  const std::string lon = f.has_position ? number(f.lon_deg, 9) : "-";
  const std::string alt = f.has_alt_msl ? number(f.alt_msl_m, 2) : "-";
  const std::string mode = f.has_mode ? std::to_string(f.mode) : "-";
  const std::string q = f.has_quality ? std::to_string(f.quality) : "-";
  const std::string sats = f.has_sats ? std::to_string(f.sats) : "-";
  const std::string hdop = f.has_hdop ? number(f.hdop, 2) : "-";
  const std::string speed = f.has_speed ? number(f.speed_mps, 3) : "-";
  const std::string course = f.has_course ? number(f.course_deg, 2) : "-";
  std::snprintf(buf, sizeof buf, "%-24s %13s %14s %9s %4s %3s %4s %5s %8s %7s\n", time.c_str(),
                lat.c_str(), lon.c_str(), alt.c_str(), mode.c_str(), q.c_str(), sats.c_str(),
                hdop.c_str(), speed.c_str(), course.c_str());
  out << buf;
}

}  // namespace

std::string format_iso8601_ms(std::int64_t utc_ms) {
  std::int64_t days = utc_ms / 86'400'000;
  std::int64_t ms = utc_ms % 86'400'000;
  if (ms < 0) {
    ms += 86'400'000;
    --days;
  }
  const CivilDate d = civil_from_days(days);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", d.year, d.month, d.day,
                static_cast<int>(ms / 3'600'000), static_cast<int>(ms / 60'000 % 60),
                static_cast<int>(ms / 1000 % 60), static_cast<int>(ms % 1000));
  return buf;
}

int run_nmea(const NmeaCommandOptions& options, std::istream& in, std::ostream& out,
             std::ostream& err) {
  NmeaParser parser;
  if (options.date) {
    CivilDate d{};
    if (!parse_date(*options.date, d)) {
      err << "nmea: bad --date '" << *options.date << "' (want yyyy-mm-dd)\n";
      return 2;
    }
    parser.set_date(d.year, d.month, d.day);
  }
  if (!options.json) {
    char header[256];
    std::snprintf(header, sizeof header, "%-24s %13s %14s %9s %4s %3s %4s %5s %8s %7s\n", "time",
                  "lat", "lon", "alt_msl", "mode", "q", "sats", "hdop", "speed", "course");
    out << header;
  }
  auto emit = [&](const GpsFix& f) {
    if (!f.has_time_of_day && !f.has_position && !f.has_mode)
      return;  // a cycle of satellites-in-view only
    if (options.json)
      print_json(f, out);
    else
      print_row(f, out);
  };
  auto on_event = [](NmeaEvent, const NmeaParser&) {};
  char buf[4096];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    if (n <= 0)
      break;
    parser.feed({reinterpret_cast<const std::uint8_t*>(buf), static_cast<std::size_t>(n)}, on_event,
                emit);
  }
  parser.finish();
  if (parser.fix_ready())
    emit(parser.fix());
  const NmeaCounters& c = parser.counters();
  err << "accepted " << c.accepted << " (decoded " << c.decoded << "), rejected "
      << c.rejected_total();
  for (std::size_t i = 0; i < kNmeaRejectCount; ++i)
    err << ", " << to_string(static_cast<NmeaReject>(i)) << ' ' << c.rejected[i];
  err << ", fixes " << c.fixes << ", garbage bytes " << c.garbage_bytes << '\n';
  return 0;
}

int run_nmea_file(const NmeaCommandOptions& options, const std::string& path,
                  std::istream& standard_input, std::ostream& out, std::ostream& err) {
  if (path == "-")
    return run_nmea(options, standard_input, out, err);
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    err << "error: " << path << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  // A directory opens as an ifstream and reads as empty: it used to print nothing and exit 0.
  if (!S_ISREG(info.st_mode) && !S_ISFIFO(info.st_mode) && !S_ISCHR(info.st_mode)) {
    const char* what = S_ISDIR(info.st_mode)    ? "a directory"
                       : S_ISBLK(info.st_mode)  ? "a block device"
                       : S_ISSOCK(info.st_mode) ? "a socket"
                                                : "not a file";
    err << "error: " << path << ": not a regular file, FIFO or terminal (" << what << ")\n";
    return 1;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    err << "error: " << path << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  return run_nmea(options, in, out, err);
}

}  // namespace traverse::drivers::gps
