// The SP1 node, one per eye (stereo pair), every frame at 5 Hz or faster (paper section 3.1.1;
// DESIGN.md sections 1 and 3): grabs a pair from a FrameSource, rectifies it (RectifyStage),
// matches it (DisparityMatcher, or SgmMatcher with stereo.toml's method = "sgm"), reprojects into
// the vehicle frame (Reprojector), labels obstacles column by column (ObstacleLabeler), finds
// negative-obstacle borders, and publishes stereo and negative-obstacle CostCellBatch messages in
// the local frame, placed with the local pose at the frame's exposure time (looked up in POSE's
// PoseHistory when bound, pose_at_time.hpp; the latest LocalPose otherwise or when the stamp is
// outside the history), and, when bound, the labelled 3D points with colour and pixel for SP2
// (msg::LabelledPoints, paper sections 3.1.1 and 3.2). The labeler's stereo noise model gets the
// camera's focal length, baseline and mount from this node's config. Colour classification (paper
// section 3.1.2) plugs in through ColourStage. Everything is taken in the constructor; a cycle
// allocates nothing and throws nothing.
#pragma once

#include <cstdint>
#include <memory>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/frame_source.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "perception/obstacles/cost_cells.hpp"
#include "perception/obstacles/negative_obstacles.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "perception/sp1/pose_at_time.hpp"
#include "perception/sp1/rectify_stage.hpp"
#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/reprojection.hpp"
#include "perception/stereo/sgm_matcher.hpp"

namespace traverse::perception {

// The colour-model classifier's place in the SP1 cycle: one BGR frame (the left image as grabbed)
// to colour cost cells (source kColour) in the local frame. Allocation-free. Optional: an SP1
// node without one publishes stereo and negative-obstacle cells only.
class ColourStage {
 public:
  virtual ~ColourStage() = default;
  // False when the image does not fit the stage (nothing written to `out`).
  virtual bool process(const drivers::camera::Image& bgr, const msg::LocalPose& pose,
                       std::int64_t stamp_ns, msg::CostCellBatch& out) = 0;
};

struct Sp1Config {
  MatcherParams matcher;
  CameraModel camera;  // the rectified left camera
  MountingPose mount;
  double max_range_m = 15.0;
  ObstacleConfig obstacles;
  std::size_t ring_slots = 2;  // frame ring; the node holds one slot while it works on it
  // A frame stamped up to this long after the history's newest pose takes that pose (POSE runs
  // every 20 ms; a real-time frame exposed since its last cycle is closest to it).
  rcs::Nanos pose_newer_tolerance = 40 * rcs::kNanosPerMilli;
  // The source stamps frames on the executive's clock (the vehicle's cameras and traverse-sim:
  // CLOCK_MONOTONIC at exposure). Then a frame exposed before the oldest pose in the history came
  // too late to be placed: it is dropped (kStale), never placed with a pose it was not taken
  // at. False (recordings, stamped with the time they were recorded): such frames take the
  // latest pose, as before.
  bool drop_stale_frames = false;
  // The operator's left image (bind_image): at most one this often (stereo.toml
  // operator.image_period_s).
  rcs::Nanos image_period = 200 * rcs::kNanosPerMilli;
  // The raw pairs for the recorder (bind_pair): at most one this often of cycle time (the vehicle
  // file's [record] pair_period_s, `traverse run --record-pair-period`); 0: every pair grabbed.
  rcs::Nanos pair_period = 0;
  // The frozen-camera check (docs/faults.md "one camera frozen"): a pair whose sampled rows are
  // identical to the previous pair's, taken after the vehicle moved, is a camera whose image
  // stopped changing. Its points are not placed until the image changes. Off for sources that
  // repeat a pair by design (a fixed pair in memory in tests).
  bool frozen_check = true;
  // What "moved" means: a camera that moved this far or turned this much since the last pair
  // cannot see the same pixels. Standing still, a noise-free image (the simulator renders none)
  // repeats honestly, so the check waits for motion.
  double frozen_min_motion_m = 0.05;
  double frozen_min_turn_rad = 0.02;
};

// Rows sampled for the frozen-camera checksum (both images of the pair): a few, spread over the
// image, so the check costs a few kB of reads per pair and no memory.
constexpr int kFrozenCheckRows = 8;

// Why a frame was bad (the most recent one is kept).
enum class Sp1FrameError : std::uint8_t {
  kNone,
  kGrab,     // the source dropped the pair (GrabStatus::kError)
  kFormat,   // the pair is neither grey nor BGR of the configured size
  kRectify,  // the rectification stage refused the pair
  kMatch,    // the matcher refused the pair
  kStale,    // exposed before the oldest pose in the history (drop_stale_frames)
  kFrozen,   // the same pixels as the previous pair although the vehicle moved (frozen_check)
};
const char* to_string(Sp1FrameError error);

struct Sp1Counters {
  std::uint64_t frames = 0;      // pairs processed into cells
  std::uint64_t bad_frames = 0;  // pairs dropped on the way (see Sp1FrameError)
  std::uint64_t no_pose = 0;     // good pairs not published: no valid LocalPose yet
  // With a pose history bound: pairs placed with the pose at their exposure time, and pairs whose
  // stamp was outside the history (placed with the latest LocalPose at the cycle's time instead:
  // a stale frame, or a source on another clock, such as a recording or traverse-sim's shm).
  std::uint64_t pose_at_exposure = 0;
  std::uint64_t pose_outside_history = 0;
  std::uint64_t cells = 0;  // stereo cells published
  std::uint64_t negative_cells = 0;
  std::uint64_t colour_cells = 0;
  std::uint64_t dropped_cells = 0;    // cells that did not fit a batch (all sources)
  std::uint64_t batches = 0;          // CostCellBatch messages written (all sources)
  std::uint64_t point_batches = 0;    // LabelledPoints messages written
  std::uint64_t labelled_points = 0;  // points in them
  std::uint64_t images = 0;           // CameraImage messages written (bind_image)
  std::uint64_t frozen_pairs = 0;     // pairs refused as frozen (kFrozen, also in bad_frames)
  std::uint64_t frozen_episodes = 0;  // times the eye was found frozen
  // With bind_pair: every pair grabbed (a frame or a drop), those written, those left out
  // between pair_period.
  std::uint64_t pairs_grabbed = 0;
  std::uint64_t pairs_written = 0;
  std::uint64_t pairs_thinned = 0;
};

// What the last good frame gave, for status and tests.
struct Sp1FrameReport {
  std::uint64_t sequence = 0;  // the source's pair sequence
  MatchStats match;
  int points = 0;
  LabelCounts labels;
  int borders = 0;
  int cells = 0;
  int negative_cells = 0;
  int colour_cells = 0;
  int labelled_points = 0;      // points sent to SP2 (0 when the output is not bound)
  double valid_fraction = 0.0;  // valid disparities / pixels
  PoseLookup pose_lookup = PoseLookup::kEmpty;  // kEmpty also when no history is bound
  std::int64_t placed_at_ns = 0;                // the pose's (and the cells') stamp
};

class Sp1Node : public rcs::Node {
 public:
  // Start-up: `source` must be open (its format fixes every size); `rectify` gives images of
  // the same size. Both must outlive the node. ready() is false when a size or parameter is
  // unusable; why() says what.
  Sp1Node(const char* name, const Sp1Config& config, drivers::camera::FrameSource& source,
          RectifyStage& rectify);
  ~Sp1Node() override;

  bool ready() const { return why_ == nullptr; }
  const char* why() const { return why_; }

  void bind(rcs::ChannelReader<msg::LocalPose> pose, rcs::ChannelWriter<msg::CostCellBatch> stereo,
            rcs::ChannelWriter<msg::CostCellBatch> negative) {
    pose_in_ = pose;
    stereo_out_ = stereo;
    negative_out_ = negative;
  }
  // Optional: POSE's history, so each pair is placed with the pose at its exposure time.
  void bind_history(rcs::ChannelReader<msg::PoseHistory> history) { history_in_ = history; }
  // Optional: colour classification of the left image (BGR sources only).
  void bind_colour(ColourStage* stage, rcs::ChannelWriter<msg::CostCellBatch> colour) {
    colour_ = stage;
    colour_out_ = colour;
  }

  const Sp1Counters& counters() const { return counters_; }
  const Sp1FrameReport& last_report() const { return report_; }
  Sp1FrameError last_error() const { return last_error_; }
  // True while the eye's image is frozen (status byte 17).
  bool frozen() const { return frozen_; }
  // The last good frame's disparities (fixed point, kDisparityScale) and labelled points.
  DisparityView disparity() const { return disparity_; }
  const Reprojector& reprojector() const { return *reprojector_; }
  // Optional: the labelled points of every placed frame, for SP2 (one message per frame).
  void bind_points(rcs::ChannelWriter<msg::LabelledPoints> points) { points_out_ = points; }
  // Optional, start-up (takes the 900 KiB message buffer): the rectified left image for the
  // operator (msg::CameraImage), at most once every config.image_period of cycle time, decimated
  // by a whole factor to fit 640 x 480. The copy is a bounded loop over the image, no allocation.
  void bind_image(rcs::ChannelWriter<msg::CameraImage> image);
  const msg::CameraImage* last_image() const { return image_.get(); }
  // Optional, start-up (takes the 1800 KiB message buffer): every grabbed pair as grabbed (before
  // rectification) for the recorder (msg::CameraPair), at most once every config.pair_period of
  // cycle time, so that a replay can feed this node what it read. Bound only while a recorder
  // records the channel: otherwise the node writes nothing extra. False (nothing bound; why()
  // unchanged) when the source's frames are larger than a CameraPair holds (640 x 480): `why`
  // says so, rather than recording cut images.
  bool bind_pair(rcs::ChannelWriter<msg::CameraPair> pair, const char*& why);
  const msg::CameraPair* last_pair() const { return pair_.get(); }

  const ObstacleLabeler& labeler() const { return *labeler_; }
  const msg::CostCellBatch& last_stereo_batch() const { return *stereo_batch_; }
  const msg::CostCellBatch& last_negative_batch() const { return *negative_batch_; }
  const msg::LabelledPoints& last_points() const { return *points_batch_; }

 protected:
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  // One grabbed pair through the whole pipeline; kNone when its cells were published.
  // `now` is the cycle's time: the stamp when the pair is placed with the latest pose.
  // The frozen-camera check of one pair (updates the check's state); true: refuse it.
  bool frozen_pair(const drivers::camera::StereoFrame& frame);
  Sp1FrameError process(const drivers::camera::StereoFrame& frame, rcs::Nanos now);
  // The pose to place `frame` with and its stamp; nullptr when there is none yet.
  const msg::LocalPose* placement(const drivers::camera::StereoFrame& frame, rcs::Nanos now,
                                  std::int64_t& stamp_ns);
  void bad(Sp1FrameError error);
  void publish(rcs::ChannelWriter<msg::CostCellBatch>& out, const msg::CostCellBatch& batch);
  // The image for the operator when its period has passed (after a successful rectification).
  void publish_image(const drivers::camera::StereoFrame& frame, rcs::Nanos now);
  // The grabbed pair (or its drop) for the recorder, when bound and its period has passed.
  void publish_pair(const drivers::camera::StereoFrame& frame,
                    const drivers::camera::GrabResult& grabbed, rcs::Nanos now);

  Sp1Config config_;
  const char* why_ = nullptr;
  drivers::camera::FrameSource* source_ = nullptr;
  RectifyStage* rectify_ = nullptr;
  ColourStage* colour_ = nullptr;
  int width_ = 0;
  int height_ = 0;

  drivers::camera::FrameRing ring_;
  std::unique_ptr<std::uint8_t[]> grey_;       // 2 x width x height: BGR frames converted
  std::unique_ptr<DisparityMatcher> matcher_;  // config.matcher.method: one of these two
  std::unique_ptr<SgmMatcher> sgm_;
  std::unique_ptr<std::int16_t[]> disparity_memory_;
  DisparityView disparity_;
  std::unique_ptr<Reprojector> reprojector_;
  std::unique_ptr<ObstacleLabeler> labeler_;
  std::unique_ptr<NegativeObstacleDetector> negative_;
  std::unique_ptr<ObstacleCostMapper> mapper_;
  std::unique_ptr<msg::CostCellBatch> stereo_batch_;
  std::unique_ptr<msg::CostCellBatch> negative_batch_;
  std::unique_ptr<msg::CostCellBatch> colour_batch_;
  std::unique_ptr<msg::LabelledPoints> points_batch_;  // 384 KiB: taken at start-up

  rcs::ChannelReader<msg::LocalPose> pose_in_;
  rcs::ChannelReader<msg::PoseHistory> history_in_;
  std::unique_ptr<msg::PoseHistory> history_;  // 3 KiB: the newest read, taken at start-up
  msg::LocalPose pose_at_exposure_;
  rcs::ChannelWriter<msg::CostCellBatch> stereo_out_;
  rcs::ChannelWriter<msg::CostCellBatch> negative_out_;
  rcs::ChannelWriter<msg::CostCellBatch> colour_out_;
  rcs::ChannelWriter<msg::LabelledPoints> points_out_;
  rcs::ChannelWriter<msg::CameraImage> image_out_;
  std::unique_ptr<msg::CameraImage> image_;
  rcs::Nanos last_image_ = 0;
  bool image_written_ = false;
  rcs::ChannelWriter<msg::CameraPair> pair_out_;
  std::unique_ptr<msg::CameraPair> pair_;
  rcs::Nanos last_pair_ = 0;
  bool pair_written_ = false;
  msg::LocalPose pose_;
  bool have_pose_ = false;

  Sp1Counters counters_;
  Sp1FrameReport report_;
  Sp1FrameError last_error_ = Sp1FrameError::kNone;
  // The frozen-camera check: the last pair's checksum and the pose it was taken at.
  bool have_checksum_ = false;
  std::uint64_t last_checksum_ = 0;
  double checked_x_m_ = 0.0, checked_y_m_ = 0.0, checked_yaw_rad_ = 0.0;
  bool frozen_ = false;
};

}  // namespace traverse::perception
