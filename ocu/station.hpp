// The operator station's reading side (DESIGN.md section 9; paper section 6; issue 27 items 1
// and 2): it attaches read-only to every channel the vehicle image shares (rcs::ChannelStore,
// ShmRole::kAttach, one channel per store so a missing one never holds up the rest, retried
// while the vehicle is not up and re-attached when the vehicle restarts), and on its own thread
// at 5-10 Hz turns what it reads into the Foxglove topics of contract section 6: every channel as
// /traverse/<name> in JSON, decoded field by field, and the well-known topics (cameras as JPEG,
// map layers as grids, plan, driven path, pose, transforms, log). Channel reads are seqlock
// copies: the vehicle never waits for the station, however slow it or its clients are.
// Everything here may allocate; none of it runs in the vehicle's cycles.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ocu/foxglove_protocol.hpp"
#include "ocu/message_catalog.hpp"
#include "ocu/vehicle_link.hpp"
#include "ocu/well_known.hpp"

namespace traverse::ocu {

struct StationOptions {
  std::string vehicle_file;
  std::string instance;         // "" the vehicle file's
  std::string board;            // one board of the vehicle file's split, "" the whole vehicle
  double rate_hz = 10.0;        // channel reads per second (5-10 Hz: the OCU link's rate)
  double big_period_s = 2.0;    // generic channels larger than kBigMessageBytes, as JSON
  double grid_period_s = 1.0;   // map layers as foxglove.Grid
  double image_period_s = 0.2;  // camera JPEGs (SP1 writes its images at 5 Hz at most)
  int jpeg_quality = 80;
  double attach_retry_s = 1.0;  // how often a missing channel is looked for again
};

// Above this a channel's JSON is big (a map, a point cloud): sent at big_period_s, and a slow
// client keeps only the newest of it.
inline constexpr std::size_t kBigMessageBytes = 64 * 1024;

enum class TopicKind : std::uint8_t {
  kChannel,       // /traverse/<channel>: the message as JSON, field by field
  kCameraImage,   // /camera/left|right: foxglove.CompressedImage (JPEG)
  kGridLayer,     // /wm1/<layer>, /wm2/<layer>: foxglove.Grid (MapLayers' cost layers)
  kGridSurface,   // /wm1/confidence, /wm1/elevation and WM2's: foxglove.Grid (MapSurface)
  kPlan,          // /plan: foxglove.PosesInFrame, the waypoints in the local frame
  kDrivenPath,    // /driven_path: foxglove.PosesInFrame, where the vehicle has been (local frame)
  kPose,          // /pose: foxglove.PoseInFrame, the local pose
  kTransforms,    // /tf: foxglove.FrameTransforms, utm -> local -> vehicle
  kLog,           // /log: foxglove.Log, the station's events
  kChannelTable,  // /ocu/channels: which channels are attached and how many messages each had
};

struct Topic {
  ChannelAdvert advert;
  TopicKind kind = TopicKind::kChannel;
  int tap = -1;           // the channel it comes from (index into the taps), -1 for none
  int layer = -1;         // kGridLayer: which layer of the source
  bool big = false;       // a slow client keeps only the newest
  bool keep_last = true;  // a new subscriber gets the last message at once
  // Advertised only while its channel is attached (a replay's own, replay_only_channel).
  bool replay_only = false;
};

// A message for every client subscribed to `topic`; the payload is shared, never copied.
struct Outgoing {
  std::uint32_t topic = 0;
  std::uint64_t stamp_ns = 0;
  std::shared_ptr<const std::string> payload;
};

// Where the station's messages go (the WebSocket server; a test's recorder).
class Sink {
 public:
  virtual ~Sink() = default;
  // Whether any client is subscribed to the topic (else it is not encoded at all).
  virtual bool wanted(std::uint32_t topic) const = 0;
  virtual void publish(const Outgoing& message) = 0;
  // A replay-only topic's channel was attached (advertise it) or is gone (unadvertise it).
  virtual void set_advertised(std::uint32_t /*topic*/, bool /*advertised*/) {}
};

class Station {
 public:
  Station();
  ~Station();
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  // Loads the vehicle file and its placement and builds the topic table; attaches nothing yet.
  bool init(const StationOptions& options, std::string& error);

  const OcuVehicle& vehicle() const { return vehicle_; }
  const std::vector<Topic>& topics() const { return topics_; }
  const Topic* find_topic(std::uint32_t id) const;
  const std::vector<ParameterValue>& parameters() const { return parameters_; }

  // The OCU thread: reads and publishes at rate_hz until `stop`.
  void run(const std::atomic<bool>& stop, Sink& sink);
  // One round of it (attach what is missing, read, publish), at `now_ns` on CLOCK_MONOTONIC
  // (the vehicle's stamps are on the same clock).
  void step(std::int64_t now_ns, Sink& sink);

  // The last message of a topic for a new subscriber (null when there is none). Thread-safe.
  std::shared_ptr<const std::string> last_message(std::uint32_t topic,
                                                  std::uint64_t& stamp_ns) const;
  // An event for /log and stderr, from any thread.
  void log(LogLevel level, std::string message);

  // Channels attached now, and the channels listed (the placement's, a replay-only one only
  // while attached).
  std::size_t attached_count() const;
  std::size_t listed_count() const;

 private:
  struct Tap;
  struct Pending;

  bool attach(Tap& tap, std::int64_t now_ns);
  void check_restart(Tap& tap);
  void read(Tap& tap, std::int64_t now_ns, bool needed);
  void publish(Sink& sink, std::uint32_t topic, std::uint64_t stamp_ns, std::string payload);
  void publish_channel(Sink& sink, const Topic& topic, Tap& tap);
  void publish_derived(Sink& sink, const Topic& topic, std::int64_t now_ns);
  void watch_events(Tap& tap);
  void build_topics();
  int find_tap(const std::string& channel) const;

  StationOptions options_;
  OcuVehicle vehicle_;
  std::vector<std::unique_ptr<Tap>> taps_;
  std::vector<Topic> topics_;
  std::vector<ParameterValue> parameters_;
  std::vector<std::int64_t> next_due_ns_;            // per topic
  std::vector<std::uint64_t> published_generation_;  // per topic: the source's, last sent
  std::vector<bool> advertised_;                     // per topic: as last told to the sink

  mutable std::mutex last_mutex_;
  std::vector<std::shared_ptr<const std::string>> last_;  // per topic
  std::vector<std::uint64_t> last_stamp_;

  std::mutex log_mutex_;
  std::deque<std::pair<LogLevel, std::string>> log_queue_;  // at most kLogQueue; oldest dropped

  std::vector<Pose2d> driven_;  // where the vehicle has been, local frame, one per 0.25 m
  std::int64_t driven_stamp_ = 0;
  std::uint64_t driven_generation_ = 0;
  std::int64_t last_table_ns_ = 0;
};

}  // namespace traverse::ocu
