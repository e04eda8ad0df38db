// SP1 outputs (paper section 3.1.1: "the corresponding 3D points are accumulated onto a 2D cost map
// of 20 cm by 20 cm cell resolution. Each cell has a cost value representing the percentage of
// OBSTACLE pixels in the cell", sent to WM1, WM2 and SP2; DESIGN.md sections 1 and 6). Obstacle
// cost cells and negative-obstacle border cells as CostCellBatch messages in the local frame, and
// the labelled 3D points with colour and pixel for SP2. Sized at construction; the per-frame
// calls allocate nothing and never throw.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "perception/obstacles/negative_obstacles.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"
#include "perception/obstacles/vehicle_frame.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

struct CostCellParams {
  double cell_size_m = 0.2;
  // The window binned, in the vehicle frame: x in [min_x_m, max_x_m), y in [-half_width_m,
  // half_width_m). Points outside it are not counted.
  double min_x_m = 0.0;
  double max_x_m = 16.0;
  double half_width_m = 10.0;
  int min_points = 2;  // ground + obstacle points a cell needs before it reports a cost
  std::uint8_t negative_cost = 250;  // cost of a negative-obstacle border cell
  // Cells where the negative-obstacle detector saw ground and no border take back its earlier
  // reports there (msg::CostCell::withdraw): a stereo mismatch's one-frame drop fades away while
  // a real ditch edge, reported frame after frame, builds confidence.
  bool withdraw_negative = false;
  // Stereo's ground points inside this frame's negative-obstacle borders (the edge and the hole
  // filled behind it) are not counted, and such a cell without obstacle points withdraws stereo's
  // earlier report there: the bottom of a ditch, seen over its edge, is ground to the labeler, and
  // its free votes would otherwise halve the border's cost in the fused map.
  bool holes_override_stereo = false;
};

// Null when the parameters are usable, else what is wrong.
const char* check_cost_cell_params(const CostCellParams& params);

// round(250 * obstacle / (obstacle + ground)), halves rounded up (3 of 4 -> 187.5 -> 188), in
// integers so every board computes the same value. 0 when there are no points.
std::uint8_t obstacle_fraction_cost(int obstacle, int ground);

// A point counter that stops at its largest value instead of wrapping (SP1's and SP2's cells).
inline std::uint16_t saturating_increment(std::uint16_t v) {
  return v == 0xffff ? v : static_cast<std::uint16_t>(v + 1);
}

// Where ObstacleCostMapper::build hands a full batch before it starts the next (SP1: the cost-cell
// channel), so that no cell of a frame is dropped for the size of one message: at 512x384 a frame
// fills three to four batches of 2048 cells.
class CostCellSink {
 public:
  virtual void emit(const msg::CostCellBatch& batch) = 0;

 protected:
  ~CostCellSink() = default;
};

class ObstacleCostMapper {
 public:
  // `params` must pass check_cost_cell_params.
  explicit ObstacleCostMapper(const CostCellParams& params);

  // One cell per window cell with at least min_points ground + obstacle points, in row-major
  // window order (x outward, then y leftward), with the cell centre moved into the local frame by
  // `pose`. kShortObstacle points count as ground (the vehicle drives over them); kCover and
  // kInvalid points are not counted. With `full`, each batch that fills is emitted to it and the
  // next begins (same stamp, next sequence), so `out` ends with the last, partly filled one;
  // without, cells beyond the batch capacity are counted in `dropped`. Returns the cells built
  // over every batch. Allocation-free.
  // With holes_override_stereo and `holes` (this frame's detector), ground points in its border
  // cells are left out and those cells without obstacle points become withdrawals.
  int build(std::span<const VehiclePoint> points, std::span<const PointLabel> labels,
            const msg::LocalPose& pose, std::int64_t stamp_ns, msg::CostCellBatch& out,
            const NegativeObstacleDetector* holes = nullptr, CostCellSink* full = nullptr);

  // The negative-obstacle borders as their own batch (source kNegativeObstacle), each cell at
  // negative_cost; then, with withdraw_negative, one withdrawal per window cell in which the
  // detector saw ground (this frame's ground map) and found no border. Returns out.count.
  // Allocation-free.
  int build_negative(const NegativeObstacleDetector& detector, const msg::LocalPose& pose,
                     std::int64_t stamp_ns, msg::CostCellBatch& out);

  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }
  const CostCellParams& params() const { return params_; }

 private:
  // The window cell of a vehicle-frame point; false outside the window.
  bool window_cell(double x_m, double y_m, std::size_t& index) const;
  // A cell of the window at its centre, moved into the local frame; cost and evidence 0.
  msg::CostCell cell_at(int ix, int iy, const VehicleToLocal& to_local) const;
  void add_negative_withdrawals(const NegativeObstacleDetector& detector,
                                const VehicleToLocal& to_local, msg::CostCellBatch& out);

  CostCellParams params_;
  int nx_ = 0;
  int ny_ = 0;
  std::unique_ptr<std::uint16_t[]> ground_;
  std::unique_ptr<std::uint16_t[]> obstacle_;
  std::unique_ptr<float[]> sum_z_;
  std::unique_ptr<std::uint8_t[]> negative_state_;  // per window cell: unseen, ground, border
  std::uint64_t sequence_ = 0;
  std::uint64_t negative_sequence_ = 0;
};

// An interleaved 8-bit colour image (the rectified reference image); data may be null (no colour).
struct RgbView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;
  bool bgr = false;  // channels in B, G, R order (the camera frames', OpenCV's) instead of R, G, B
};

// One labelled 3D point for SP2 (paper section 3.2: "labeled pixels with associated (x, y, z)
// positions"), and one eye's points of one frame with the pose they were taken at: the message
// types themselves (firmware_like/msg/perception_messages.hpp), so the channel carries the buffer
// as it is.
using LabelledPoint = msg::LabelledPoint;
using LabelledPointBuffer = msg::LabelledPoints;
using msg::kLabelledPointCapacity;

// The texture measures of one pixel of a packed 3-byte image (either channel order: intensity is
// the mean of the three) from its 3x3 neighbourhood, which must lie inside the image: the Local
// Binary Pattern and the contrast, as msg::LabelledPoint documents them.
void texture_at(const std::uint8_t* centre, int stride_bytes, std::uint8_t& lbp,
                std::uint8_t& contrast);

// Copies the labelled (not kInvalid) points into `out`, keeping every k-th one with the smallest k
// that fits the capacity, and takes each point's colour from `image` at (u, v) (black when the
// image is null or the pixel outside it; has_colour says whether an image was given) and its
// texture_at measures (0 on the image border). Leaves
// out.sequence alone. Returns out.count. Allocation-free.
int fill_labelled_points(std::span<const VehiclePoint> points, std::span<const PointLabel> labels,
                         const RgbView& image, const msg::LocalPose& pose, std::int64_t stamp_ns,
                         LabelledPointBuffer& out);

}  // namespace traverse::perception
