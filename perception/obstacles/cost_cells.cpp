#include "perception/obstacles/cost_cells.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::perception {

namespace {

int cells_in(double length_m, double cell_m) {
  return static_cast<int>(std::floor(length_m / cell_m + 1e-9));
}

void start_batch(msg::CostCellBatch& out, msg::CostSource source, std::int64_t stamp_ns,
                 std::uint64_t sequence) {
  out.stamp_ns = stamp_ns;
  out.sequence = sequence;
  out.source = source;
  out.frame = msg::MapFrame::kLocal;
  out.count = 0;
  out.dropped = 0;
}

void push_cell(msg::CostCellBatch& out, const msg::CostCell& cell) {
  if (out.count < msg::kCostCellBatchCapacity)
    out.cells[out.count++] = cell;
  else
    ++out.dropped;
}

int intensity(const std::uint8_t* px) {
  return (px[0] + px[1] + px[2]) / 3;
}

}  // namespace

void texture_at(const std::uint8_t* centre, int stride_bytes, std::uint8_t& lbp,
                std::uint8_t& contrast) {
  // Clockwise from the top-left: bit 7 first.
  const std::ptrdiff_t s = stride_bytes;
  const std::ptrdiff_t offsets[8] = {-s - 3, -s, -s + 3, 3, s + 3, s, s - 3, -3};
  const int c = intensity(centre);
  int code = 0, lo = c, hi = c;
  for (int k = 0; k < 8; ++k) {
    const int n = intensity(centre + offsets[k]);
    code = (code << 1) | (n >= c ? 1 : 0);
    lo = n < lo ? n : lo;
    hi = n > hi ? n : hi;
  }
  lbp = static_cast<std::uint8_t>(code);
  contrast = static_cast<std::uint8_t>(hi - lo);
}

const char* check_cost_cell_params(const CostCellParams& p) {
  if (!(p.cell_size_m >= 0.05 && p.cell_size_m <= 2.0))
    return "cell_size_m must be in 0.05..2";
  if (!(p.max_x_m > p.min_x_m))
    return "max_x_m must be above min_x_m";
  if (!(p.half_width_m > 0.0))
    return "half_width_m must be positive";
  const double nx = (p.max_x_m - p.min_x_m) / p.cell_size_m;
  const double ny = 2.0 * p.half_width_m / p.cell_size_m;
  if (nx * ny > 1'000'000.0)
    return "the window has too many cells (at most 1000000)";
  if (p.min_points < 1)
    return "min_points must be at least 1";
  if (p.negative_cost > 250)
    return "negative_cost must be in 0..250";
  return nullptr;
}

std::uint8_t obstacle_fraction_cost(int obstacle, int ground) {
  const std::int64_t total = static_cast<std::int64_t>(obstacle) + ground;
  if (total <= 0 || obstacle <= 0)
    return 0;
  // floor(250 * o / t + 1/2) = floor((500 * o + t) / (2 * t)).
  return static_cast<std::uint8_t>((500 * static_cast<std::int64_t>(obstacle) + total) /
                                   (2 * total));
}

ObstacleCostMapper::ObstacleCostMapper(const CostCellParams& params)
    : params_(params),
      nx_(std::max(cells_in(params.max_x_m - params.min_x_m, params.cell_size_m), 1)),
      ny_(std::max(cells_in(2.0 * params.half_width_m, params.cell_size_m), 1)),
      ground_(std::make_unique<std::uint16_t[]>(static_cast<std::size_t>(nx_) * ny_)),
      obstacle_(std::make_unique<std::uint16_t[]>(static_cast<std::size_t>(nx_) * ny_)),
      sum_z_(std::make_unique<float[]>(static_cast<std::size_t>(nx_) * ny_)),
      negative_state_(std::make_unique<std::uint8_t[]>(static_cast<std::size_t>(nx_) * ny_)) {}

msg::CostCell ObstacleCostMapper::cell_at(int ix, int iy, const VehicleToLocal& to_local) const {
  const PlanarPoint centre = to_local(params_.min_x_m + (ix + 0.5) * params_.cell_size_m,
                                      -params_.half_width_m + (iy + 0.5) * params_.cell_size_m);
  msg::CostCell cell;
  cell.x_m = static_cast<float>(centre.x_m);
  cell.y_m = static_cast<float>(centre.y_m);
  return cell;
}

bool ObstacleCostMapper::window_cell(double x_m, double y_m, std::size_t& index) const {
  const double fx = (x_m - params_.min_x_m) / params_.cell_size_m;
  const double fy = (y_m + params_.half_width_m) / params_.cell_size_m;
  if (!(fx >= 0.0 && fx < nx_ && fy >= 0.0 && fy < ny_))
    return false;
  index = static_cast<std::size_t>(static_cast<int>(fy)) * nx_ + static_cast<std::size_t>(fx);
  return true;
}

int ObstacleCostMapper::build(std::span<const VehiclePoint> points,
                              std::span<const PointLabel> labels, const msg::LocalPose& pose,
                              std::int64_t stamp_ns, msg::CostCellBatch& out,
                              const NegativeObstacleDetector* holes, CostCellSink* full) {
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_;
  std::fill_n(ground_.get(), cells, std::uint16_t{0});
  std::fill_n(obstacle_.get(), cells, std::uint16_t{0});
  std::fill_n(sum_z_.get(), cells, 0.0f);
  // The scratch negative_state_ (also add_negative_withdrawals'): here 1 where a border lies.
  // Untouched (and unread) when holes do not override stereo, so that costs nothing per frame.
  const bool holes_override = params_.holes_override_stereo && holes != nullptr;
  if (holes_override) {
    std::fill_n(negative_state_.get(), cells, std::uint8_t{0});
    std::size_t c = 0;
    for (const NegativeBorderCell& b : holes->borders())
      if (window_cell(b.x_m, b.y_m, c))
        negative_state_[c] = 1;
  }
  const auto in_hole = [&](std::size_t c) { return holes_override && negative_state_[c] != 0; };

  const std::size_t n = std::min(points.size(), labels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const PointLabel label = labels[i];
    const bool is_obstacle = label == PointLabel::kObstacle;
    if (!is_obstacle && label != PointLabel::kGround && label != PointLabel::kShortObstacle)
      continue;
    const VehiclePoint& p = points[i];
    std::size_t c = 0;
    if (!window_cell(p.x, p.y, c) || (!is_obstacle && in_hole(c)))
      continue;
    if (is_obstacle)
      obstacle_[c] = saturating_increment(obstacle_[c]);
    else
      ground_[c] = saturating_increment(ground_[c]);
    sum_z_[c] += p.z;
  }

  start_batch(out, msg::CostSource::kStereo, stamp_ns, sequence_++);
  int emitted = 0;  // cells in the batches already handed to `full`
  const auto push = [&](const msg::CostCell& cell) {
    if (full != nullptr && out.count == msg::kCostCellBatchCapacity) {
      full->emit(out);
      emitted += static_cast<int>(out.count);
      start_batch(out, msg::CostSource::kStereo, stamp_ns, sequence_++);
    }
    push_cell(out, cell);
  };
  const VehicleToLocal to_local(pose);
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const std::size_t c = static_cast<std::size_t>(iy) * nx_ + static_cast<std::size_t>(ix);
      const int total = ground_[c] + obstacle_[c];
      if (total < params_.min_points) {
        if (in_hole(c)) {
          msg::CostCell cell = cell_at(ix, iy, to_local);
          cell.withdraw = 1;  // cost 0, evidence 0: takes back stereo's earlier free vote
          push(cell);
        }
        continue;
      }
      msg::CostCell cell = cell_at(ix, iy, to_local);
      cell.height_m = sum_z_[c] / static_cast<float>(total);
      cell.cost = obstacle_fraction_cost(obstacle_[c], ground_[c]);
      cell.evidence = static_cast<std::uint8_t>(std::min(total, 255));
      push(cell);
    }
  }
  return emitted + static_cast<int>(out.count);
}

int ObstacleCostMapper::build_negative(const NegativeObstacleDetector& detector,
                                       const msg::LocalPose& pose, std::int64_t stamp_ns,
                                       msg::CostCellBatch& out) {
  start_batch(out, msg::CostSource::kNegativeObstacle, stamp_ns, negative_sequence_++);
  const VehicleToLocal to_local(pose);
  for (const NegativeBorderCell& b : detector.borders()) {
    const PlanarPoint centre = to_local(b.x_m, b.y_m);
    msg::CostCell cell;
    cell.x_m = static_cast<float>(centre.x_m);
    cell.y_m = static_cast<float>(centre.y_m);
    cell.height_m = b.height_m;
    cell.cost = params_.negative_cost;
    cell.evidence = 1;
    push_cell(out, cell);
  }
  if (params_.withdraw_negative)
    add_negative_withdrawals(detector, to_local, out);
  return out.count;
}

void ObstacleCostMapper::add_negative_withdrawals(const NegativeObstacleDetector& detector,
                                                  const VehicleToLocal& to_local,
                                                  msg::CostCellBatch& out) {
  enum : std::uint8_t { kUnseen = 0, kGround = 1, kBorder = 2 };
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_;
  std::fill_n(negative_state_.get(), cells, kUnseen);
  const NegativeObstacleParams& np = detector.params();
  std::size_t c = 0;
  for (int iy = 0; iy < detector.cells_y(); ++iy) {
    const double y = -np.half_width_m + (iy + 0.5) * np.cell_size_m;
    for (int ix = 0; ix < detector.cells_x(); ++ix) {
      if (detector.points_in(ix, iy) >= np.min_points &&
          window_cell(np.min_x_m + (ix + 0.5) * np.cell_size_m, y, c))
        negative_state_[c] = kGround;
    }
  }
  for (const NegativeBorderCell& b : detector.borders()) {
    if (window_cell(b.x_m, b.y_m, c))
      negative_state_[c] = kBorder;
  }
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      if (negative_state_[static_cast<std::size_t>(iy) * nx_ + static_cast<std::size_t>(ix)] !=
          kGround)
        continue;
      msg::CostCell cell = cell_at(ix, iy, to_local);
      cell.cost = 0;
      cell.evidence = 0;  // a clearing vote carries no height
      cell.withdraw = 1;
      push_cell(out, cell);
    }
  }
}

int fill_labelled_points(std::span<const VehiclePoint> points, std::span<const PointLabel> labels,
                         const RgbView& image, const msg::LocalPose& pose, std::int64_t stamp_ns,
                         LabelledPointBuffer& out) {
  const std::size_t n = std::min(points.size(), labels.size());
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < n; ++i)
    labelled += labels[i] != PointLabel::kInvalid ? 1 : 0;
  const std::size_t stride = labelled <= kLabelledPointCapacity
                                 ? 1
                                 : (labelled + kLabelledPointCapacity - 1) / kLabelledPointCapacity;

  out.stamp_ns = stamp_ns;
  out.pose_x_m = pose.x_m;
  out.pose_y_m = pose.y_m;
  out.pose_yaw_rad = pose.yaw_rad;
  out.count = 0;
  out.skipped = 0;
  out.stride = static_cast<std::uint32_t>(stride);
  out.has_colour = image.data != nullptr ? 1 : 0;
  const int red = image.bgr ? 2 : 0;
  std::size_t seen = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] == PointLabel::kInvalid)
      continue;
    if (seen++ % stride != 0) {
      ++out.skipped;
      continue;
    }
    const VehiclePoint& p = points[i];
    LabelledPoint& q = out.points[out.count++];
    q.x_m = p.x;
    q.y_m = p.y;
    q.z_m = p.z;
    q.u = p.u;
    q.v = p.v;
    q.label = labels[i];
    q.r = q.g = q.b = 0;
    q.texture = q.contrast = 0;
    if (image.data != nullptr && p.u < image.width && p.v < image.height) {
      const std::uint8_t* px = image.data + static_cast<std::ptrdiff_t>(p.v) * image.stride_bytes +
                               static_cast<std::ptrdiff_t>(p.u) * 3;
      q.r = px[red];
      q.g = px[1];
      q.b = px[2 - red];
      if (p.u > 0 && p.v > 0 && p.u + 1 < image.width && p.v + 1 < image.height)
        texture_at(px, image.stride_bytes, q.texture, q.contrast);
    }
  }
  return static_cast<int>(out.count);
}

}  // namespace traverse::perception
