// Messages of sensory processing (DESIGN.md sections 1 and 4; paper sections 3.1.1 and 3.2): the
// labelled 3D points SP1 sends up to SP2, "labeled pixels with associated (x, y, z) positions",
// each with the colour of its pixel in the reference image and the pose they were taken at.
// Board-safe: no OpenCV, no perception headers (msg depends on nothing of ours).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// The obstacle labeler's pixel classes (paper section 3.1.1); perception::PointLabel is this type.
enum class PointLabel : std::uint8_t {
  kInvalid = 0,
  kGround = 1,
  kObstacle = 2,
  kShortObstacle = 3,  // steep but under 5 cm: pebbles the vehicle drives over
  kCover = 4,          // over 1.5 m above the ground: canopy the vehicle passes under
};

struct LabelledPoint {
  float x_m = 0.0f;  // vehicle frame (x forward, y left, z up) at the batch's pose
  float y_m = 0.0f;
  float z_m = 0.0f;
  std::uint16_t u = 0;  // reference-image (rectified left) pixel
  std::uint16_t v = 0;
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  PointLabel label = PointLabel::kInvalid;
  // SP2's texture measures of the pixel's 3x3 neighbourhood in intensity (R+G+B)/3 (paper section
  // 3.2): the Local Binary Pattern (bit k set when neighbour k, clockwise from the top-left, is at
  // least the centre) and the contrast (largest minus smallest). 0 without colour or at the border.
  std::uint8_t texture = 0;
  std::uint8_t contrast = 0;
  std::uint8_t reserved[2] = {};
};
static_assert(sizeof(LabelledPoint) == 24);

template <>
struct MessageFields<LabelledPoint> {
  static constexpr const char* kName = "LabelledPoint";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(LabelledPoint, x_m, "m", "vehicle frame (x forward) at the batch pose"),
      TRAVERSE_MSG_FIELD(LabelledPoint, y_m, "m", "vehicle frame (y left) at the batch pose"),
      TRAVERSE_MSG_FIELD(LabelledPoint, z_m, "m", "vehicle frame (z up) at the batch pose"),
      TRAVERSE_MSG_FIELD(LabelledPoint, u, "px", "reference-image (rectified left) column"),
      TRAVERSE_MSG_FIELD(LabelledPoint, v, "px", "reference-image (rectified left) row"),
      TRAVERSE_MSG_FIELD(LabelledPoint, r, "", "red of the pixel"),
      TRAVERSE_MSG_FIELD(LabelledPoint, g, "", "green of the pixel"),
      TRAVERSE_MSG_FIELD(LabelledPoint, b, "", "blue of the pixel"),
      TRAVERSE_MSG_FIELD(LabelledPoint, label, "",
                         "PointLabel: 0 invalid, 1 ground, 2 obstacle, 3 short obstacle, 4 cover"),
      TRAVERSE_MSG_FIELD(LabelledPoint, texture, "",
                         "Local Binary Pattern of the 3x3 intensity neighbourhood"),
      TRAVERSE_MSG_FIELD(LabelledPoint, contrast, "",
                         "largest minus smallest intensity of the 3x3 neighbourhood"),
      TRAVERSE_MSG_FIELD(LabelledPoint, reserved, "", "zero"),
  };
};
static_assert(layout_complete<LabelledPoint>());

// One eye's labelled points of one frame (SP1 to SP2), at most kLabelledPointCapacity
// (capacities.hpp). Too large for one UDP datagram (like MapLayers): the channel lives in process
// memory or shared memory.
struct LabelledPoints {
  static constexpr std::uint16_t kTypeId = 150;
  static constexpr const char* kTypeName = "LabelledPoints";
  std::int64_t stamp_ns = 0;
  double pose_x_m = 0.0;  // the LocalPose the points were placed with (local frame)
  double pose_y_m = 0.0;
  double pose_yaw_rad = 0.0;
  std::uint64_t sequence = 0;  // the camera pair's sequence number
  std::uint32_t count = 0;
  std::uint32_t skipped = 0;    // labelled points left out by the decimation
  std::uint32_t stride = 1;     // every stride-th labelled point is kept
  std::uint8_t has_colour = 0;  // 0: r, g, b are 0 (grey camera, or colour not registered)
  std::uint8_t reserved[3] = {};
  LabelledPoint points[kLabelledPointCapacity] = {};
};
static_assert(sizeof(LabelledPoints) == 56 + 24 * kLabelledPointCapacity);

template <>
struct MessageFields<LabelledPoints> {
  static constexpr const char* kName = LabelledPoints::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(LabelledPoints, stamp_ns, "ns", "time of the frame"),
      TRAVERSE_MSG_FIELD(LabelledPoints, pose_x_m, "m", "LocalPose x the points were placed with"),
      TRAVERSE_MSG_FIELD(LabelledPoints, pose_y_m, "m", "LocalPose y the points were placed with"),
      TRAVERSE_MSG_FIELD(LabelledPoints, pose_yaw_rad, "rad",
                         "LocalPose heading the points were placed with"),
      TRAVERSE_MSG_FIELD(LabelledPoints, sequence, "", "the camera pair sequence number"),
      TRAVERSE_MSG_FIELD(LabelledPoints, count, "count", "points in use at the front of points"),
      TRAVERSE_MSG_FIELD(LabelledPoints, skipped, "count",
                         "labelled points left out by the decimation"),
      TRAVERSE_MSG_FIELD(LabelledPoints, stride, "", "every stride-th labelled point is kept"),
      TRAVERSE_MSG_FIELD(LabelledPoints, has_colour, "",
                         "0: r, g, b are 0 (grey camera or colour not registered)"),
      TRAVERSE_MSG_FIELD(LabelledPoints, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(LabelledPoints, points, "", "the labelled points"),
  };
};
static_assert(layout_complete<LabelledPoints>());

// One eye's left image for the operator (paper section 6: "the OCU shows the cameras"; issue 27),
// written by the SP1 node at most every image_period_s: the rectified left frame as SP1 matched it,
// in colour when rectification keeps the grabbed geometry (the colour frame is then the
// rectified one), else the rectified grey image with r = g = b. RGB8, row-major, row 0 at the top,
// width x height pixels at the front of `pixels` (3 bytes each, no row padding).
struct CameraImage {
  static constexpr std::uint16_t kTypeId = 172;
  static constexpr const char* kTypeName = "CameraImage";
  std::int64_t stamp_ns = 0;         // the SP1 cycle that took the frame (executive clock)
  std::uint64_t frame_sequence = 0;  // the camera pair's sequence number
  std::uint64_t generation = 0;      // increments with every image written
  std::uint16_t width = 0;           // <= kCameraImageMaxWidth
  std::uint16_t height = 0;          // <= kCameraImageMaxHeight
  std::uint8_t decimation = 1;       // each pixel is every decimation-th of the frame, both ways
  std::uint8_t colour = 0;           // 1: colour; 0: grey copied into r, g and b
  std::uint8_t reserved[2] = {};
  std::uint8_t pixels[kCameraImageMaxWidth * kCameraImageMaxHeight * 3] = {};
};
static_assert(sizeof(CameraImage) == 32 + 3 * kCameraImageMaxWidth * kCameraImageMaxHeight);

template <>
struct MessageFields<CameraImage> {
  static constexpr const char* kName = CameraImage::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(CameraImage, stamp_ns, "ns", "the SP1 cycle that took the frame"),
      TRAVERSE_MSG_FIELD(CameraImage, frame_sequence, "", "the camera pair sequence number"),
      TRAVERSE_MSG_FIELD(CameraImage, generation, "", "increments with every image written"),
      TRAVERSE_MSG_FIELD(CameraImage, width, "px", "image width, at most 640"),
      TRAVERSE_MSG_FIELD(CameraImage, height, "px", "image height, at most 480"),
      TRAVERSE_MSG_FIELD(CameraImage, decimation, "",
                         "every decimation-th pixel of the frame in both directions"),
      TRAVERSE_MSG_FIELD(CameraImage, colour, "", "1 colour, 0 grey copied into r, g and b"),
      TRAVERSE_MSG_FIELD(CameraImage, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(CameraImage, pixels, "",
                         "RGB8 row-major from the top row, width x height x 3 bytes in use"),
  };
};
static_assert(layout_complete<CameraImage>());

// One eye's stereo pair as SP1 grabbed it, before rectification (issue 28: "camera pairs are
// recorded"; docs/recording.md), so that `traverse replay` can feed SP1 exactly what it read:
// written by SP1 only while a recorder records its `sp1_*.pair` channel, at most one per
// [record] pair_period_s. A pair the source dropped (GrabStatus::kError) is written too, without
// pixels, so a replayed SP1 sees the drop in the same cycle. `pixels` holds the left image, then
// the right one right after it, each width x height x channels bytes, row-major from the top, no
// row padding (so the recorder's trailing-zero trim leaves only the two images).
struct CameraPair {
  static constexpr std::uint16_t kTypeId = 151;
  static constexpr const char* kTypeName = "CameraPair";
  std::int64_t stamp_ns = 0;         // the SP1 cycle that grabbed it (executive clock)
  std::int64_t frame_stamp_ns = 0;   // the source's stamp of the pair (its own time base)
  std::uint64_t frame_sequence = 0;  // the source's pair sequence number
  std::uint64_t pair_number = 0;     // 1, 2, ...: every pair SP1 grabbed, written or not
  std::uint16_t width = 0;           // <= kCameraPairMaxWidth
  std::uint16_t height = 0;          // <= kCameraPairMaxHeight
  std::uint8_t channels = 0;         // bytes per pixel: 1 grey, 3 BGR
  std::uint8_t dropped = 0;          // 1: the source dropped this pair (no pixels)
  std::uint8_t grab_error = 0;       // with dropped: drivers::camera::GrabError
  std::uint8_t reserved[1] = {};
  std::uint8_t pixels[2 * kCameraPairMaxWidth * kCameraPairMaxHeight * 3] = {};
};
static_assert(sizeof(CameraPair) == 40 + 6 * kCameraPairMaxWidth * kCameraPairMaxHeight);

template <>
struct MessageFields<CameraPair> {
  static constexpr const char* kName = CameraPair::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(CameraPair, stamp_ns, "ns", "the SP1 cycle that grabbed the pair"),
      TRAVERSE_MSG_FIELD(CameraPair, frame_stamp_ns, "ns",
                         "the source's stamp of the pair (its own time base)"),
      TRAVERSE_MSG_FIELD(CameraPair, frame_sequence, "", "the camera pair sequence number"),
      TRAVERSE_MSG_FIELD(CameraPair, pair_number, "",
                         "1, 2, ...: every pair SP1 grabbed, so a gap is a pair not written"),
      TRAVERSE_MSG_FIELD(CameraPair, width, "px", "image width, at most 640"),
      TRAVERSE_MSG_FIELD(CameraPair, height, "px", "image height, at most 480"),
      TRAVERSE_MSG_FIELD(CameraPair, channels, "", "bytes per pixel: 1 grey, 3 BGR"),
      TRAVERSE_MSG_FIELD(CameraPair, dropped, "", "1: the source dropped this pair (no pixels)"),
      TRAVERSE_MSG_FIELD(CameraPair, grab_error, "",
                         "with dropped: the source's GrabError (drivers/camera)"),
      TRAVERSE_MSG_FIELD(CameraPair, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(CameraPair, pixels, "",
                         "left image then right image, each width x height x channels bytes"),
  };
};
static_assert(layout_complete<CameraPair>());

}  // namespace traverse::msg
