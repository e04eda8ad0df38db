// The counter epoch of an authenticated sender (docs/security.md "The channel bridge"; issue 29
// item 3: counters survive restarts): a bridge datagram's counter is (epoch << 32) + the datagrams
// sent since start, and the epoch must grow from one start to the next, or a receiver that kept
// running would take the restarted sender's datagrams for replays. The epoch is kept in a saved
// file; each start takes the larger of the saved epoch + 1 and the real-time clock's seconds
// (so a lost file on a board with a set clock still moves on) and saves it, synced, before the
// first datagram is sent. Start-up code only: it reads and fsyncs a file.
#pragma once

#include <cstdint>
#include <string>

namespace traverse::rcs {

struct CounterEpoch {
  std::uint32_t epoch = 0;
  std::string warning;  // non-empty: said once at start-up (a damaged or missing file)
};

// Reads `path` (missing: a first start), picks the next epoch, and saves it. `realtime_s` is the
// real-time clock's seconds since 1970 (CLOCK_REALTIME; a board without a battery-backed clock may
// start in 1970). False with `error` (naming the file) when the epoch cannot be saved, or when it
// would pass 2^32 - 1: a sender must then not start, since its counters might repeat.
bool next_counter_epoch(const std::string& path, std::int64_t realtime_s, CounterEpoch& out,
                        std::string& error);

}  // namespace traverse::rcs
