// `traverse can dump`: candump-format lines from a CAN interface (DESIGN.md section 5).
#include "tools/can_dump_command.hpp"

#include <poll.h>

#include <array>
#include <chrono>
#include <cstring>

#include "drivers/can/can_socket.hpp"
#include "drivers/can/candump.hpp"
#include "firmware_like/rcs/clock.hpp"

namespace traverse::drivers::can {

namespace {
constexpr int kPollMillis = 50;
// A lost interface is retried with the socket's backoff for this long before giving up.
constexpr rcs::Nanos kGiveUpAfter = 30 * rcs::kNanosPerSecond;

rcs::Nanos wall_clock_now() {
  // candump logs wall-clock time; the monotonic clock below only bounds the run.
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(since_epoch).count();
}
}  // namespace

int run_can_dump(const CanDumpOptions& options, const std::atomic<bool>& stop, std::ostream& out,
                 std::ostream& err) {
  const std::string name = options.interface.empty() ? std::string("can") : options.interface;
  if (name.size() >= kMaxInterfaceName) {
    err << "can dump: interface name '" << name << "' is longer than " << (kMaxInterfaceName - 1)
        << " characters\n";
    return 1;
  }
  CanSocket socket;
  const int error = options.fd >= 0 ? socket.adopt(options.fd) : socket.open(name);
  if (error != 0) {
    err << "can dump: cannot open CAN interface '" << name << "': " << std::strerror(error)
        << " (errno " << error << ")\n";
    return 1;
  }
  socket.enable_error_frames(kAllErrors);

  rcs::MonotonicClock clock;
  const rcs::Nanos start = clock.now();
  const auto limit = static_cast<rcs::Nanos>(options.seconds * 1e9);
  std::uint64_t frames = 0;
  rcs::Nanos lost_since = -1;
  std::array<char, kMaxCandumpLine> line{};
  while (!stop.load(std::memory_order_relaxed)) {
    const rcs::Nanos now = clock.now();
    if (limit > 0 && now - start >= limit)
      break;
    if (socket.poll(now) != PollStatus::kOpen) {
      if (lost_since < 0)
        lost_since = now;
      if (now - lost_since > kGiveUpAfter) {
        err << "can dump: CAN interface '" << name
            << "' went away: " << std::strerror(socket.last_errno()) << "\n";
        return 2;
      }
      clock.sleep_until(now + kPollMillis * rcs::kNanosPerMilli);
      continue;
    }
    lost_since = -1;
    pollfd p{socket.fd(), POLLIN, 0};
    ::poll(&p, 1, kPollMillis);
    CanFrame frame;
    for (;;) {
      const ReadResult r = socket.read(frame, wall_clock_now());
      if (r.status != ReadStatus::kFrame)
        break;
      CandumpRecord record;
      // Microseconds, as candump writes them, so canplayer and friends read the log back.
      const rcs::Nanos stamp = frame.timestamp - frame.timestamp % rcs::kNanosPerMicro;
      if (!record_from_frame(frame, name, stamp, record))
        continue;
      const std::size_t n = format_candump_line(record, line);
      out.write(line.data(), static_cast<std::streamsize>(n));
      if (options.annotator != nullptr)
        options.annotator->annotate(frame, out);
      out.put('\n');
      if (options.max_frames > 0 && ++frames >= options.max_frames) {
        out.flush();
        return 0;
      }
    }
    out.flush();
  }
  return 0;
}

}  // namespace traverse::drivers::can
