#include "perception/colour_model/colour_classifier.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::perception {

std::uint8_t colour_cost(float p_ground) {
  const float cost = std::clamp((1.0F - p_ground) * 250.0F, 0.0F, 250.0F);
  return static_cast<std::uint8_t>(std::lround(cost));
}

float fuse_probability(float previous, float current, float w, float c) {
  return (w * previous + c * current) / (w + c);
}

float next_fusion_weight(float w, float c, float w_max) {
  return w < w_max ? std::min(w + c, w_max) : w;
}

const char* to_string(GroundUpdate update) {
  switch (update) {
    case GroundUpdate::kNone:
      return "none";
    case GroundUpdate::kFirstModel:
      return "first model";
    case GroundUpdate::kUpdated:
      return "updated";
    case GroundUpdate::kMatchedPrior:
      return "matched a priori model";
    case GroundUpdate::kLearningStarted:
      return "learning started";
    case GroundUpdate::kLearningExtended:
      return "learning extended";
    case GroundUpdate::kLearningContinued:
      return "learning continued";
    case GroundUpdate::kModelCreated:
      return "model created";
    case GroundUpdate::kModelReplaced:
      return "model replaced";
  }
  return "unknown";
}

bool obstacles_in_trapezoid(const GroundCamera& camera, const RowSpans& trapezoid,
                            const msg::LocalPose& pose, std::span<const msg::CostCell> cells,
                            std::uint8_t min_cost) {
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  auto inside = [&](double x, double y, double z) {
    PixelPoint p;
    if (!project_to_image(camera, x, y, z, p))
      return false;
    // The pixel whose centre is nearest (centres at integer coordinates).
    const double fu = std::floor(p.u + 0.5), fv = std::floor(p.v + 0.5);
    if (fv < trapezoid.y0 || fv >= trapezoid.y1)
      return false;
    const int v = static_cast<int>(fv);
    return fu >= trapezoid.begin[v] && fu < trapezoid.end[v];
  };
  for (const msg::CostCell& cell : cells) {
    if (cell.cost < min_cost)
      continue;
    const double dx = cell.x_m - pose.x_m, dy = cell.y_m - pose.y_m;
    const double x = c * dx + s * dy, y = -s * dx + c * dy;  // local to vehicle frame
    if (inside(x, y, 0.0) || inside(x, y, std::max(0.0, static_cast<double>(cell.height_m))))
      return true;
  }
  return false;
}

// --- GroundCellPlacer ---------------------------------------------------------------------------

GroundCellPlacer::GroundCellPlacer(const GroundCamera& camera, double max_range_m,
                                   int obstacle_cost)
    : points_(new GroundPoint[kReducedPixels]),
      valid_(new bool[kReducedPixels]),
      touched_(new std::uint32_t[kReducedPixels]),
      max_range_m_(max_range_m),
      obstacle_cost_(obstacle_cost) {
  for (int v = 0; v < kReducedHeight; ++v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      // Centre of the reduced pixel's block in full-image pixel coordinates.
      const double u0 = reduced_block_start(u, camera.width, kReducedWidth);
      const double u1 = reduced_block_start(u + 1, camera.width, kReducedWidth);
      const double v0 = reduced_block_start(v, camera.height, kReducedHeight);
      const double v1 = reduced_block_start(v + 1, camera.height, kReducedHeight);
      const int i = v * kReducedWidth + u;
      valid_[i] = pixel_to_ground(camera, (u0 + u1 - 1.0) / 2.0, (v0 + v1 - 1.0) / 2.0, max_range_m,
                                  points_[i]);
    }
  }
  // A cell of slack on each side: the vehicle is anywhere inside its own cell.
  side_ = static_cast<int>(std::ceil(2.0 * max_range_m / kColourCellSizeM)) + 3;
  grid_.reset(new Accumulator[static_cast<std::size_t>(side_) * side_]);
  std::fill_n(grid_.get(), static_cast<std::size_t>(side_) * side_, Accumulator{0, 0});
}

bool GroundCellPlacer::ground_point(int u, int v, GroundPoint& out) const {
  const int i = v * kReducedWidth + u;
  if (!valid_[i])
    return false;
  out = points_[i];
  return true;
}

void GroundCellPlacer::place(const std::array<std::uint8_t, kReducedPixels>& costs,
                             const msg::LocalPose& pose, msg::CostCellBatch& out) {
  out.source = msg::CostSource::kColour;
  out.frame = msg::MapFrame::kLocal;
  out.count = 0;
  out.dropped = 0;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const auto base_x =
      static_cast<long>(std::floor((pose.x_m - max_range_m_) / kColourCellSizeM)) - 1;
  const auto base_y =
      static_cast<long>(std::floor((pose.y_m - max_range_m_) / kColourCellSizeM)) - 1;
  int touched = 0;
  run_base_.fill(-1);
  // Bottom rows first: they are nearest, and keep their cells when the batch is full.
  for (int v = kReducedHeight - 1; v >= 0; --v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      const int i = v * kReducedWidth + u;
      int at = i;  // the pixel whose ground point this one's cost goes to
      if (obstacle_cost_ > 0) {
        int& base = run_base_[static_cast<std::size_t>(u)];
        if (costs[i] < obstacle_cost_)
          base = -1;
        else if (base < 0 && valid_[i])
          base = i;
        if (base >= 0)
          at = base;
      }
      if (!valid_[at])
        continue;
      const GroundPoint& p = points_[at];
      const double lx = pose.x_m + c * p.x - s * p.y;
      const double ly = pose.y_m + s * p.x + c * p.y;
      const long ix = static_cast<long>(std::floor(lx / kColourCellSizeM)) - base_x;
      const long iy = static_cast<long>(std::floor(ly / kColourCellSizeM)) - base_y;
      if (ix < 0 || iy < 0 || ix >= side_ || iy >= side_)
        continue;
      const auto cell = static_cast<std::uint32_t>(iy * side_ + ix);
      Accumulator& a = grid_[cell];
      if (a.count == 0)
        touched_[touched++] = cell;
      a.sum += costs[i];
      ++a.count;
    }
  }
  for (int k = 0; k < touched; ++k) {
    const std::uint32_t cell = touched_[k];
    Accumulator& a = grid_[cell];
    if (out.count < msg::kCostCellBatchCapacity) {
      msg::CostCell& o = out.cells[out.count++];
      const long ix = static_cast<long>(cell % static_cast<std::uint32_t>(side_)) + base_x;
      const long iy = static_cast<long>(cell / static_cast<std::uint32_t>(side_)) + base_y;
      o.x_m = static_cast<float>((static_cast<double>(ix) + 0.5) * kColourCellSizeM);
      o.y_m = static_cast<float>((static_cast<double>(iy) + 0.5) * kColourCellSizeM);
      o.height_m = 0.0F;
      o.cost = static_cast<std::uint8_t>((a.sum + a.count / 2U) / a.count);
      o.evidence = static_cast<std::uint8_t>(std::min<std::uint16_t>(a.count, 255));
    } else {
      ++out.dropped;
    }
    a = Accumulator{0, 0};
  }
}

// --- ColourClassifier ---------------------------------------------------------------------------

ColourClassifier::ColourClassifier(const ColourModelConfig& config)
    : config_(config),
      random_(config.seed),
      placer_(config.camera, config.max_range_m, config.obstacle_cost) {
  trapezoid_ok_ = ground_trapezoid(config_.camera, config_.area, corners_, spans_);
  reset_fusion();
}

void ColourClassifier::reset_fusion() {
  fused_.fill(0.0F);
  costs_.fill(0);
  labels_.fill(0);
  have_labels_ = false;
  fusion_w_ = 0.0F;
}

std::uint8_t ColourClassifier::learning_block(const msg::LocalPose& pose,
                                              bool obstacles_in_trapezoid) const {
  std::uint8_t block = kLearningAllowed;
  if (obstacles_in_trapezoid)
    block |= kBlockedObstacles;
  if (std::fabs(pose.yaw_rate_rad_s) > config_.max_turn_rate_rad_s)
    block |= kBlockedTurning;
  if (std::fabs(pose.speed_mps) < config_.min_speed_mps)
    block |= kBlockedStationary;
  return block;
}

ColourFrameReport ColourClassifier::process(const BgrView& image, const msg::LocalPose& pose,
                                            bool obstacles_in_trapezoid, std::int64_t stamp_ns,
                                            msg::CostCellBatch& out) {
  ColourFrameReport report;
  out.stamp_ns = stamp_ns;
  out.sequence = sequence_++;
  out.source = msg::CostSource::kColour;
  out.frame = msg::MapFrame::kLocal;
  out.count = 0;
  out.dropped = 0;
  if (image.width != config_.camera.width || image.height != config_.camera.height ||
      !reduce_image(image, reduced_)) {
    return report;
  }
  report.ok = true;
  report.blocked = learning_block(pose, obstacles_in_trapezoid);
  report.trapezoid_pixels = trapezoid_ok_ ? spans_.pixel_count() : 0;
  if (report.blocked == kLearningAllowed && report.trapezoid_pixels > 0)
    learn_ground(image, report);
  sample_background(image, pose, report);
  classify();
  placer_.place(costs_, pose, out);
  report.learning = learning_;
  report.learning_frames_left = learning_ ? learning_left_ : 0;
  return report;
}

void ColourClassifier::learn_ground(const BgrView& image, ColourFrameReport& report) {
  frame_histogram_.clear();
  for (int v = spans_.y0; v < spans_.y1; ++v) {
    for (int u = spans_.begin[v]; u < spans_.end[v]; ++u) {
      const std::uint8_t* p = image.pixel(u, v);
      frame_histogram_.add(p[2], p[1]);
    }
  }
  if (!frame_histogram_.normalise())
    return;

  if (models_.ground_count == 0) {
    // The paper's initial ground model: the region in front of the vehicle is ground.
    ColourModel& m = models_.ground[0];
    m.histogram = frame_histogram_;
    m.weight = config_.model_c;
    m.uses = 1;
    models_.ground_count = 1;
    report.update = GroundUpdate::kFirstModel;
    report.model = 0;
    report.distance = 0.0;
    return;
  }

  double best = 2.0;
  int best_learned = -1;
  bool best_is_prior = false;
  for (int i = 0; i < models_.ground_count; ++i) {
    const double d = histogram_distance(frame_histogram_, models_.ground[i].histogram);
    if (d < best) {
      best = d;
      best_learned = i;
      best_is_prior = false;
    }
  }
  for (int i = 0; i < models_.prior_count; ++i) {
    if (models_.priors[i].model_class != ModelClass::kGround)
      continue;
    const double d = histogram_distance(frame_histogram_, models_.priors[i].histogram);
    if (d < best) {
      best = d;
      best_is_prior = true;
    }
  }
  report.distance = best;

  if (best < config_.match_distance) {
    if (best_is_prior) {
      report.update = GroundUpdate::kMatchedPrior;
    } else {
      ColourModel& m = models_.ground[best_learned];
      fuse_histogram(m.histogram, m.weight, frame_histogram_, config_.model_c, config_.model_w_max);
      ++m.uses;
      report.update = GroundUpdate::kUpdated;
      report.model = best_learned;
    }
    // A matching frame is not more different: learning mode runs down.
    if (learning_ && --learning_left_ <= 0)
      finish_learning(report);
    return;
  }

  const bool full = models_.ground_count >= config_.max_ground_models;
  if (full && !config_.replace_when_full && !learning_)
    return;
  if (!learning_) {
    learning_ = true;
    learning_left_ = config_.learning_frames;
    candidate_ = frame_histogram_;
    candidate_distance_ = best;
    report.update = GroundUpdate::kLearningStarted;
    return;
  }
  if (best > candidate_distance_) {
    candidate_ = frame_histogram_;
    candidate_distance_ = best;
    learning_left_ = config_.learning_frames;
    report.update = GroundUpdate::kLearningExtended;
    return;
  }
  report.update = GroundUpdate::kLearningContinued;
  if (--learning_left_ <= 0)
    finish_learning(report);
}

void ColourClassifier::finish_learning(ColourFrameReport& report) {
  learning_ = false;
  learning_left_ = 0;
  int slot = models_.ground_count;
  if (models_.ground_count < config_.max_ground_models) {
    ++models_.ground_count;
    report.update = GroundUpdate::kModelCreated;
  } else {
    slot = 0;
    for (int i = 1; i < models_.ground_count; ++i) {
      if (models_.ground[i].uses < models_.ground[slot].uses)
        slot = i;
    }
    report.update = GroundUpdate::kModelReplaced;
  }
  ColourModel& m = models_.ground[slot];
  m.histogram = candidate_;
  m.weight = config_.model_c;
  m.uses = 1;
  report.model = slot;
}

void ColourClassifier::sample_background(const BgrView& image, const msg::LocalPose& pose,
                                         ColourFrameReport& report) {
  const int samples = config_.background_samples;
  if (samples <= 0)
    return;
  frame_histogram_.clear();
  int list = 0;
  if (have_labels_) {
    for (int i = 0; i < kReducedPixels; ++i) {
      if (labels_[i] != 0)
        background_list_[list++] = static_cast<std::uint16_t>(i);
    }
  }
  const int width = image.width, height = image.height;
  if (list > 0) {
    // Random pixels of the full image inside reduced pixels labelled background last frame.
    for (int k = 0; k < samples; ++k) {
      const int i = background_list_[random_.below(static_cast<std::uint32_t>(list))];
      const int ru = i % kReducedWidth, rv = i / kReducedWidth;
      const int u0 = reduced_block_start(ru, width, kReducedWidth);
      const int u1 = reduced_block_start(ru + 1, width, kReducedWidth);
      const int v0 = reduced_block_start(rv, height, kReducedHeight);
      const int v1 = reduced_block_start(rv + 1, height, kReducedHeight);
      const int u = u0 + static_cast<int>(random_.below(static_cast<std::uint32_t>(u1 - u0)));
      const int v = v0 + static_cast<int>(random_.below(static_cast<std::uint32_t>(v1 - v0)));
      const std::uint8_t* p = image.pixel(u, v);
      frame_histogram_.add(p[2], p[1]);
    }
    report.background_from_labels = true;
  } else {
    // Start-up: above the horizon and a margin below it, in case the sky is all there is above.
    const double limit = horizon_row(config_.camera, pose.pitch_rad) + config_.horizon_margin_px;
    const int rows = std::clamp(static_cast<int>(std::ceil(limit)), 0, height);
    if (rows == 0)
      return;
    for (int k = 0; k < samples; ++k) {
      const int u = static_cast<int>(random_.below(static_cast<std::uint32_t>(width)));
      const int v = static_cast<int>(random_.below(static_cast<std::uint32_t>(rows)));
      const std::uint8_t* p = image.pixel(u, v);
      frame_histogram_.add(p[2], p[1]);
    }
  }
  frame_histogram_.normalise();
  fuse_histogram(models_.background.histogram, models_.background.weight, frame_histogram_,
                 config_.model_c, config_.model_w_max);
  ++models_.background.uses;
  report.background_samples = samples;
}

void ColourClassifier::classify() {
  // P_ground depends only on the bin: 900 evaluations instead of one per pixel and model.
  for (int bin = 0; bin < kColourBinCount; ++bin) {
    const int r = bin / kColourBins, g = bin % kColourBins;
    // The lowest 8-bit value of each bin maps back to it.
    const auto r8 = static_cast<std::uint8_t>((r * 256 + kColourBins - 1) / kColourBins);
    const auto g8 = static_cast<std::uint8_t>((g * 256 + kColourBins - 1) / kColourBins);
    bin_probability_[bin] = ground_probability(models_, r8, g8, config_.unknown_probability);
  }
  const float w = fusion_w_, c = config_.fusion_c;
  for (int i = 0; i < kReducedPixels; ++i) {
    const std::uint8_t* p = &reduced_.bgr[3 * i];
    const float pg = bin_probability_[colour_bin(p[2], p[1])];
    const float pt = fuse_probability(fused_[i], pg, w, c);
    fused_[i] = pt;
    costs_[i] = colour_cost(pt);
    labels_[i] = pt < config_.background_threshold ? 1 : 0;
  }
  fusion_w_ = next_fusion_weight(w, c, config_.fusion_w_max);
  have_labels_ = true;
}

}  // namespace traverse::perception
