// The channel recorder (issue 28; paper section 6.1: the NIST team recorded the vehicle's data
// and replayed it single-step): every channel of the board, or a configured set, into MCAP files
// (firmware_like/record/mcap_writer.hpp) with the executive's timestamps. Fixed memory on the
// controller's side: its cycle, run by the executive after the groups it records, reads each
// recorded channel's new messages straight into a ring allocated at start-up; a writer thread
// outside every cycle encodes, compresses and writes them. A message that does not fit in the ring
// is dropped and counted per channel; the cycle never waits (unless told to, in lockstep, where
// there is no deadline and a complete file is worth more). Files rotate by size or time; past a
// disk budget the oldest this recorder wrote is deleted. Camera images are kept at most one per
// image_period_s; SP1's raw pairs come at most one per pair_period_s. docs/recording.md.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/periodic.hpp"
#include "firmware_like/record/mcap_format.hpp"

namespace traverse::rcs {
class ChannelStore;
}

namespace traverse::record {

class ByteRing;
class McapWriter;

struct RecorderOptions {
  // The file, or with rotation the files' stem: NAME.mcap becomes NAME_0000.mcap, NAME_0001.mcap..
  std::string path;
  std::vector<std::string> channels;  // empty: every channel of the store
  Compression compression = Compression::kZstd;
  int zstd_level = 1;
  std::size_t ring_bytes = std::size_t{64} << 20;
  std::size_t chunk_bytes = std::size_t{1} << 20;
  std::uint64_t rotate_bytes = 0;       // 0: no rotation by size
  double rotate_s = 0.0;                // 0: no rotation by time (recorded clock)
  std::uint64_t disk_budget_bytes = 0;  // 0: keep every file
  double image_period_s = 1.0;          // CameraImage channels: at most one image per this (0: all)
  // SP1's raw camera pairs (sp1_*.pair, msg::CameraPair): the recording's one rate key for them,
  // applied by SP1 itself (the board hands it over), which writes a pair only while its channel
  // is recorded: at most one per this many seconds of cycle time; 0: every pair SP1 grabbed, the
  // only setting under which `traverse replay` can run SP1 again (docs/recording.md).
  double pair_period_s = 0.0;
  // Lockstep: the cycle waits for room instead of dropping (there is no deadline to miss, and the
  // file is then the same on every run). Real time: false.
  bool wait_for_room = false;
  // Written as the Metadata record "traverse.run" at the front of every file: what replay needs
  // to build the same controller (the runner's config folder, goal, learning switches).
  std::vector<std::pair<std::string, std::string>> metadata;
};

// Per recorded channel, what happened to its messages.
struct RecordedChannel {
  std::string topic;  // the channel's name
  std::string type_name;
  std::uint64_t recorded = 0;  // written to the files
  std::uint64_t dropped = 0;   // no room in the ring
  std::uint64_t missed = 0;    // overwritten in the channel before the recorder's cycle read them
  std::uint64_t skipped = 0;   // camera images between image_period_s
};

class Recorder final : public rcs::Periodic {
 public:
  Recorder();
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Start-up: binds the channels, writes the schemas, sizes the ring and the writer.
  bool init(rcs::ChannelStore& store, const RecorderOptions& options, std::string& error);
  // Start-up: opens the first file and starts the writer thread (the only allocation after
  // init; it must come before the executive starts). `clock`, in real time: the executive's
  // clock, read as each message is taken, so that its log time is when it was read. A late
  // recorder cycle reads messages released after its own scheduled start, and a log time before
  // the message's own stamp would be a lie. Without one (lockstep) the log time is the cycle's
  // scheduled start, the same on every run.
  bool start(std::string& error, const rcs::Clock* clock = nullptr);
  // Shut-down: the cycle must no longer run; the writer writes what the ring holds, ends the file
  // (summary and footer) and stops. Idempotent.
  void stop();

  const char* name() const override { return "recorder"; }
  void run_cycle(const rcs::CycleContext& context) override;

  // After stop(): the counts per channel and the files written (oldest first, deleted ones out).
  const std::vector<RecordedChannel>& channels() const { return counts_; }
  std::vector<std::string> files() const;
  std::uint64_t write_errors() const { return write_errors_.load(std::memory_order_relaxed); }
  // The counts as JSON (channels, files, errors), for tests and reports. Shut-down code.
  std::string counts_json() const;
  // Writes counts_json() beside the recording as STEM.counts.json (STEM: the path without
  // .mcap); returns that path, "" when it cannot be written. Shut-down code.
  std::string write_counts_file() const;

 private:
  struct Source {
    rcs::ChannelCore* core = nullptr;
    std::uint64_t next = 0;
    std::uint32_t slots = 1;
    bool queued = false;
    rcs::Nanos min_interval = 0;
    rcs::Nanos last_kept = 0;
    bool kept_any = false;
  };
  const rcs::Clock* clock_ = nullptr;
  void writer_loop();
  bool write_one(std::span<const std::byte> record);
  bool open_file(std::uint32_t index);
  void rotate();
  void enforce_budget();
  void path_of(std::uint32_t index, char* out, std::size_t size) const;

  RecorderOptions options_;
  std::vector<Source> sources_;
  std::vector<RecordedChannel> counts_;
  // Per channel, the counters the cycle and the writer keep (relaxed atomics: read after stop).
  std::unique_ptr<std::atomic<std::uint64_t>[]> dropped_, missed_, skipped_, recorded_;
  std::unique_ptr<std::uintptr_t[]> scratch_;
  std::unique_ptr<ByteRing> ring_;
  std::unique_ptr<McapWriter> writer_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> writer_ready_{false};
  std::atomic<std::uint64_t> write_errors_{0};
  bool started_ = false;
  bool stopped_ = false;

  // The writer thread's.
  bool rotating_ = false;
  std::string stem_;
  std::uint32_t file_index_ = 0;
  std::uint32_t oldest_index_ = 0;
  std::int64_t file_first_time_ = -1;
  std::vector<std::uint64_t> closed_sizes_;  // by file index, sized at init
  std::uint64_t closed_total_ = 0;
  std::uint32_t max_files_ = 0;
};

}  // namespace traverse::record
