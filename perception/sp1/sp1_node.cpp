#include "perception/sp1/sp1_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "firmware_like/msg/module_status_layouts.hpp"

namespace traverse::perception {

namespace camera = drivers::camera;

const char* to_string(Sp1FrameError error) {
  switch (error) {
    case Sp1FrameError::kNone:
      return "none";
    case Sp1FrameError::kGrab:
      return "grab";
    case Sp1FrameError::kFormat:
      return "format";
    case Sp1FrameError::kRectify:
      return "rectify";
    case Sp1FrameError::kMatch:
      return "match";
    case Sp1FrameError::kStale:
      return "stale";
    case Sp1FrameError::kFrozen:
      return "frozen";
  }
  return "?";
}

namespace {

// BT.601 luma in integers (the weights OpenCV's BGR2GRAY uses), so every board agrees.
void bgr_to_grey(const camera::Image& in, std::uint8_t* out) {
  for (int y = 0; y < in.height; ++y) {
    const std::uint8_t* s = in.row(y);
    std::uint8_t* d = out + static_cast<std::ptrdiff_t>(y) * in.width;
    for (int x = 0; x < in.width; ++x, s += 3)
      d[x] = static_cast<std::uint8_t>((s[0] * 1868 + s[1] * 9617 + s[2] * 4899 + 8192) >> 14);
  }
}

// FNV-1a over kFrozenCheckRows rows of both images, spread evenly from top to bottom: a pair
// that repeats the previous one gives the same value, a changed image almost surely not.
std::uint64_t sampled_rows_checksum(const camera::StereoFrame& frame) {
  std::uint64_t h = 14695981039346656037ull;
  for (const camera::Image* image : {&frame.left, &frame.right}) {
    const std::size_t row_bytes = static_cast<std::size_t>(image->width) *
                                  (image->format == camera::PixelFormat::kBgr8 ? 3 : 1);
    for (int i = 0; i < kFrozenCheckRows; ++i) {
      const int y = (2 * i + 1) * image->height / (2 * kFrozenCheckRows);
      const std::uint8_t* row = image->row(y);
      for (std::size_t x = 0; x < row_bytes; ++x)
        h = (h ^ row[x]) * 1099511628211ull;
    }
  }
  return h;
}

// The whole factor by which `size` must be divided (rounding up) to fit `limit`.
int decimation_for(int size, int limit) {
  return (size + limit - 1) / limit;
}

}  // namespace

Sp1Node::Sp1Node(const char* name, const Sp1Config& config, camera::FrameSource& source,
                 RectifyStage& rectify)
    : Node(name), config_(config), source_(&source), rectify_(&rectify) {
  const camera::ImageFormat& format = source.format();
  width_ = format.width;
  height_ = format.height;
  stereo_batch_ = std::make_unique<msg::CostCellBatch>();
  negative_batch_ = std::make_unique<msg::CostCellBatch>();
  colour_batch_ = std::make_unique<msg::CostCellBatch>();
  points_batch_ = std::make_unique<msg::LabelledPoints>();
  history_ = std::make_unique<msg::PoseHistory>();
  if (!format.valid()) {
    why_ = "frame source format invalid (not open?)";
    return;
  }
  if (config.camera.focal_px <= 0.0 || config.camera.baseline_m <= 0.0) {
    why_ = "camera focal length and baseline must be positive";
    return;
  }
  if ((why_ = check_obstacle_params(config.obstacles.labeler)) != nullptr ||
      (why_ = check_negative_obstacle_params(config.obstacles.negative)) != nullptr ||
      (why_ = check_cost_cell_params(config.obstacles.cells)) != nullptr)
    return;
  if (!ring_.allocate(format, config.ring_slots)) {
    why_ = "frame ring: bad slot count";
    return;
  }
  if (format.format == camera::PixelFormat::kBgr8)
    grey_ = std::make_unique<std::uint8_t[]>(2 * static_cast<std::size_t>(width_) * height_);
  if (config.matcher.method == MatcherMethod::kSemiGlobal) {
    sgm_ = std::make_unique<SgmMatcher>(width_, height_, config.matcher);
    if (!sgm_->ready()) {
      why_ = sgm_->why();
      return;
    }
  } else {
    matcher_ = std::make_unique<DisparityMatcher>(width_, height_, config.matcher);
    if (!matcher_->ready()) {
      why_ = matcher_->why();
      return;
    }
  }
  disparity_memory_ = std::make_unique<std::int16_t[]>(static_cast<std::size_t>(width_) * height_);
  disparity_ = DisparityView{disparity_memory_.get(), width_, height_, width_};
  for (int i = 0; i < width_ * height_; ++i)
    disparity_memory_[static_cast<std::size_t>(i)] = kInvalidDisparity;
  reprojector_ = std::make_unique<Reprojector>(config.camera, config.mount, width_, height_,
                                               config.max_range_m);
  // The labeler's tolerance is the disparity error through this camera's f B
  // (obstacle_labeler.hpp).
  ObstacleParams labeler_params = config.obstacles.labeler;
  labeler_params.camera = config.camera;
  labeler_params.mount = config.mount;
  labeler_ = std::make_unique<ObstacleLabeler>(labeler_params, width_, height_);
  negative_ = std::make_unique<NegativeObstacleDetector>(config.obstacles.negative);
  mapper_ = std::make_unique<ObstacleCostMapper>(config.obstacles.cells);
}

Sp1Node::~Sp1Node() = default;

void Sp1Node::always(const rcs::CycleContext&) {
  // The pose is read even while idle, so the first frame after kStart is placed at once.
  msg::LocalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0) {
    pose_ = pose;
    have_pose_ = true;
  }
  if (history_in_.valid())
    history_in_.read(*history_);  // an old history stays: its poses are still the past's
}

const msg::LocalPose* Sp1Node::placement(const camera::StereoFrame& frame, rcs::Nanos now,
                                         std::int64_t& stamp_ns) {
  report_.pose_lookup = PoseLookup::kEmpty;
  if (history_in_.valid()) {
    report_.pose_lookup =
        pose_at(*history_, frame.timestamp, pose_at_exposure_, config_.pose_newer_tolerance);
    if (found(report_.pose_lookup)) {
      ++counters_.pose_at_exposure;
      stamp_ns = frame.timestamp;
      return &pose_at_exposure_;
    }
    if (report_.pose_lookup != PoseLookup::kEmpty)
      ++counters_.pose_outside_history;
  }
  // Stamped on the executive's clock (the time base of LocalPose and the world model), not the
  // source's, which for a recording is the time it was recorded.
  stamp_ns = now;
  return have_pose_ ? &pose_ : nullptr;
}

void Sp1Node::bad(Sp1FrameError error) {
  ++counters_.bad_frames;
  last_error_ = error;
}

void Sp1Node::publish(rcs::ChannelWriter<msg::CostCellBatch>& out,
                      const msg::CostCellBatch& batch) {
  counters_.dropped_cells += batch.dropped;
  if (out.valid()) {
    out.write(batch);
    ++counters_.batches;
  }
}

void Sp1Node::bind_image(rcs::ChannelWriter<msg::CameraImage> image) {
  image_out_ = image;
  image_ = std::make_unique<msg::CameraImage>();
}

void Sp1Node::publish_image(const camera::StereoFrame& frame, rcs::Nanos now) {
  if (!image_out_.valid() || (image_written_ && now - last_image_ < config_.image_period))
    return;
  const int step = std::max(decimation_for(width_, msg::kCameraImageMaxWidth),
                            decimation_for(height_, msg::kCameraImageMaxHeight));
  const int w = (width_ + step - 1) / step;
  const int h = (height_ + step - 1) / step;
  msg::CameraImage& m = *image_;
  // The grabbed colour frame is the rectified image only when rectification keeps its geometry
  // (pass-through); otherwise the rectified grey image is what SP1 matched.
  const bool colour =
      ring_.format().format == camera::PixelFormat::kBgr8 && rectify_->keeps_geometry();
  std::uint8_t* out = m.pixels;
  if (colour) {
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = frame.left.row(y * step);
      for (int x = 0; x < w; ++x, out += 3) {
        const std::uint8_t* bgr = row + static_cast<std::ptrdiff_t>(x) * step * 3;
        out[0] = bgr[2];
        out[1] = bgr[1];
        out[2] = bgr[0];
      }
    }
  } else {
    const GreyView grey = rectify_->left();
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = grey.row(y * step);
      for (int x = 0; x < w; ++x, out += 3)
        out[0] = out[1] = out[2] = row[x * step];
    }
  }
  m.stamp_ns = now;
  m.frame_sequence = frame.sequence;
  ++m.generation;
  m.width = static_cast<std::uint16_t>(w);
  m.height = static_cast<std::uint16_t>(h);
  m.decimation = static_cast<std::uint8_t>(step);
  m.colour = colour ? 1 : 0;
  image_out_.write(m);
  ++counters_.images;
  last_image_ = now;
  image_written_ = true;
}

bool Sp1Node::bind_pair(rcs::ChannelWriter<msg::CameraPair> pair, const char*& why) {
  if (width_ > msg::kCameraPairMaxWidth || height_ > msg::kCameraPairMaxHeight) {
    why = "frames larger than a recorded CameraPair holds (640 x 480 per image)";
    return false;
  }
  pair_out_ = pair;
  pair_ = std::make_unique<msg::CameraPair>();
  return true;
}

void Sp1Node::publish_pair(const camera::StereoFrame& frame, const camera::GrabResult& grabbed,
                           rcs::Nanos now) {
  if (!pair_out_.valid())
    return;
  ++counters_.pairs_grabbed;
  if (pair_written_ && now - last_pair_ < config_.pair_period) {
    ++counters_.pairs_thinned;
    return;
  }
  msg::CameraPair& m = *pair_;
  const camera::ImageFormat& format = ring_.format();
  const bool dropped = grabbed.status == camera::GrabStatus::kError;
  const std::size_t image_bytes = format.bytes();
  // Only the bytes the last pair used are cleared: the rest of the buffer is zero already.
  const std::size_t used = m.dropped != 0 || m.width == 0 ? 0 : 2 * image_bytes;
  m.stamp_ns = now;
  m.frame_stamp_ns = dropped ? 0 : frame.timestamp;
  m.frame_sequence = dropped ? 0 : frame.sequence;
  m.pair_number = counters_.pairs_grabbed;
  m.width = static_cast<std::uint16_t>(width_);
  m.height = static_cast<std::uint16_t>(height_);
  m.channels = static_cast<std::uint8_t>(camera::bytes_per_pixel(format.format));
  m.dropped = dropped ? 1 : 0;
  m.grab_error = dropped ? static_cast<std::uint8_t>(grabbed.error) : 0;
  if (dropped) {
    std::memset(m.pixels, 0, used);
  } else {
    // Packed rows (the slot's stride may be wider than a row), left image then right image.
    const std::size_t row_bytes = static_cast<std::size_t>(format.stride());
    for (int side = 0; side < 2; ++side) {
      const camera::Image& image = side == 0 ? frame.left : frame.right;
      std::uint8_t* out = m.pixels + static_cast<std::size_t>(side) * image_bytes;
      for (int y = 0; y < height_; ++y)
        std::memcpy(out + static_cast<std::size_t>(y) * row_bytes, image.row(y), row_bytes);
    }
  }
  pair_out_.write(m);
  ++counters_.pairs_written;
  last_pair_ = now;
  pair_written_ = true;
}

bool Sp1Node::frozen_pair(const camera::StereoFrame& frame) {
  if (!config_.frozen_check)
    return false;
  const std::uint64_t checksum = sampled_rows_checksum(frame);
  const bool same = have_checksum_ && checksum == last_checksum_;
  const double moved = std::hypot(pose_.x_m - checked_x_m_, pose_.y_m - checked_y_m_);
  const double turned = std::abs(std::remainder(pose_.yaw_rad - checked_yaw_rad_, 2.0 * M_PI));
  const bool moving =
      have_pose_ && (moved >= config_.frozen_min_motion_m || turned >= config_.frozen_min_turn_rad);
  // Frozen: the same pixels although the camera moved; it stays frozen while they stay the same.
  // The reference pose moves on only with a changed image, so creeping slower than the motion
  // limit per pair still adds up.
  const bool frozen = same && (frozen_ || moving);
  if (frozen && !frozen_)
    ++counters_.frozen_episodes;
  frozen_ = frozen;
  if (!same || !have_checksum_) {
    last_checksum_ = checksum;
    have_checksum_ = true;
    checked_x_m_ = pose_.x_m;
    checked_y_m_ = pose_.y_m;
    checked_yaw_rad_ = pose_.yaw_rad;
  }
  if (frozen)
    ++counters_.frozen_pairs;
  return frozen;
}

Sp1FrameError Sp1Node::process(const camera::StereoFrame& frame, rcs::Nanos now) {
  const camera::ImageFormat& format = ring_.format();
  if (!frame.left.matches(format) || !frame.right.matches(format))
    return Sp1FrameError::kFormat;
  if (frozen_pair(frame))
    return Sp1FrameError::kFrozen;  // the points it would give are the past's, at today's pose
  // Before the matcher's work: a pair that cannot be placed is not worth matching.
  if (config_.drop_stale_frames && history_in_.valid() && history_->count > 0 &&
      frame.timestamp < history_->samples[0].stamp_ns)
    return Sp1FrameError::kStale;
  GreyView left{frame.left.data, width_, height_, frame.left.stride};
  GreyView right{frame.right.data, width_, height_, frame.right.stride};
  if (format.format == camera::PixelFormat::kBgr8) {
    std::uint8_t* grey_left = grey_.get();
    std::uint8_t* grey_right = grey_left + static_cast<std::ptrdiff_t>(width_) * height_;
    bgr_to_grey(frame.left, grey_left);
    bgr_to_grey(frame.right, grey_right);
    left = GreyView{grey_left, width_, height_, width_};
    right = GreyView{grey_right, width_, height_, width_};
  }
  if (!rectify_->rectify(left, right))
    return Sp1FrameError::kRectify;
  publish_image(frame, now);
  MatchStats stats;
  const MatchStatus matched =
      sgm_ ? sgm_->match(rectify_->left(), rectify_->right(), disparity_, &stats)
           : matcher_->match(rectify_->left(), rectify_->right(), disparity_, &stats);
  if (matched != MatchStatus::kOk)
    return Sp1FrameError::kMatch;

  Sp1FrameReport& r = report_;
  r = Sp1FrameReport{};
  r.sequence = frame.sequence;
  r.match = stats;
  r.valid_fraction = static_cast<double>(stats.valid) / (static_cast<double>(width_) * height_);
  r.points = reprojector_->reproject(disparity_);
  r.labels = labeler_->label(reprojector_->points());
  const auto points = reprojector_->points().first(labeler_->labels().size());
  r.borders = negative_->detect(points, labeler_->labels());
  std::int64_t stamp_ns = now;
  const msg::LocalPose* placed = placement(frame, now, stamp_ns);
  if (placed == nullptr) {
    ++counters_.no_pose;
    return Sp1FrameError::kNone;  // a good frame, with nowhere to put it yet
  }
  const msg::LocalPose& pose = *placed;
  r.placed_at_ns = stamp_ns;
  // A frame's cells in as many batches as they fill: each full one is published as it fills.
  struct StereoSink final : CostCellSink {
    Sp1Node& node;
    explicit StereoSink(Sp1Node& n) : node(n) {}
    void emit(const msg::CostCellBatch& batch) override { node.publish(node.stereo_out_, batch); }
  } sink(*this);
  r.cells = mapper_->build(points, labeler_->labels(), pose, stamp_ns, *stereo_batch_,
                           negative_.get(), &sink);
  counters_.cells += static_cast<std::uint64_t>(r.cells);
  publish(stereo_out_, *stereo_batch_);
  r.negative_cells = mapper_->build_negative(*negative_, pose, stamp_ns, *negative_batch_);
  counters_.negative_cells += static_cast<std::uint64_t>(r.negative_cells);
  if (r.negative_cells > 0 || negative_batch_->dropped > 0)
    publish(negative_out_, *negative_batch_);
  if (points_out_.valid()) {
    // Colour from the grabbed left image, which is the reference image when rectification keeps
    // its geometry (pass-through); otherwise the points go without colour.
    RgbView colour;
    if (format.format == camera::PixelFormat::kBgr8 && rectify_->keeps_geometry())
      colour = RgbView{frame.left.data, width_, height_, frame.left.stride, true};
    r.labelled_points =
        fill_labelled_points(points, labeler_->labels(), colour, pose, stamp_ns, *points_batch_);
    points_batch_->sequence = frame.sequence;
    points_out_.write(*points_batch_);
    ++counters_.point_batches;
    counters_.labelled_points += static_cast<std::uint64_t>(r.labelled_points);
  }
  if (colour_ != nullptr && format.format == camera::PixelFormat::kBgr8 &&
      colour_->process(frame.left, pose, stamp_ns, *colour_batch_)) {
    r.colour_cells = colour_batch_->count;
    counters_.colour_cells += colour_batch_->count;
    publish(colour_out_, *colour_batch_);
  }
  return Sp1FrameError::kNone;
}

rcs::NodeState Sp1Node::execute(const rcs::CycleContext& context) {
  if (!ready()) {
    set_error_code(1);
    return rcs::NodeState::kError;
  }
  camera::StereoFrame& slot = ring_.next();
  const camera::GrabResult grabbed = source_->grab(slot);
  // Before the pipeline: the pair as grabbed (processing reads the slot, never writes it).
  if (grabbed.status == camera::GrabStatus::kFrame || grabbed.status == camera::GrabStatus::kError)
    publish_pair(slot, grabbed, context.now);
  if (grabbed.status == camera::GrabStatus::kError) {
    bad(Sp1FrameError::kGrab);
  } else if (grabbed.status == camera::GrabStatus::kFrame) {
    const Sp1FrameError error = process(slot, context.now);
    if (error != Sp1FrameError::kNone)
      bad(error);
    else
      ++counters_.frames;
  }
  set_error_code(0);
  return rcs::NodeState::kExec;
}

void Sp1Node::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  namespace at = msg::sp1_status;
  std::memset(bytes, 0, sizeof bytes);
  msg::put_status_u32(bytes, at::kFrames, counters_.frames);
  msg::put_status_u32(bytes, at::kBadFrames, counters_.bad_frames);
  msg::put_status_u16(bytes, at::kValidFraction,
                      static_cast<std::uint64_t>(report_.valid_fraction * 10000.0 + 0.5));
  msg::put_status_u16(bytes, at::kCells, report_.cells);
  msg::put_status_u32(bytes, at::kDroppedCells, counters_.dropped_cells);
  bytes[at::kLastError] = static_cast<std::uint8_t>(last_error_);
  bytes[at::kFrozen] = frozen_ ? 1 : 0;
  msg::put_status_u32(bytes, at::kFrozenPairs, counters_.frozen_pairs);
}

}  // namespace traverse::perception
