// Foxglove's well-known message schemas (foxglove.CompressedImage, Grid, PoseInFrame,
// PosesInFrame, FrameTransforms, Log) as JSON Schema, and the conversions of Traverse's messages
// into them, so that Foxglove shows the cameras, the map layers, the plan, the pose and the log
// with no plug-in (issue 27 item 2; paper section 6: the OCU shows the cameras, every map layer
// by source and the planned path). JSON encoding: byte fields are base64 strings, as Foxglove's
// JSON encoding of these schemas has them. Host code: it allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace traverse::ocu {

// Frames the station's transforms and messages name (docs/ocu.md "Frames").
inline constexpr const char* kFrameUtm = "utm";          // WM2, GlobalPose (easting, northing)
inline constexpr const char* kFrameLocal = "local";      // WM1, LocalPose, the plan (odometry)
inline constexpr const char* kFrameVehicle = "vehicle";  // the vehicle (x forward, y left)

// Standard base64 (RFC 4648, with padding).
std::string base64(std::span<const std::uint8_t> bytes);

// The schemas: their names (schemaName) and JSON Schema texts.
inline constexpr const char* kCompressedImageName = "foxglove.CompressedImage";
inline constexpr const char* kGridName = "foxglove.Grid";
inline constexpr const char* kPoseInFrameName = "foxglove.PoseInFrame";
inline constexpr const char* kPosesInFrameName = "foxglove.PosesInFrame";
inline constexpr const char* kFrameTransformsName = "foxglove.FrameTransforms";
inline constexpr const char* kLogName = "foxglove.Log";
std::string compressed_image_schema();
std::string grid_schema();
std::string pose_in_frame_schema();
std::string poses_in_frame_schema();
std::string frame_transforms_schema();
std::string log_schema();

// Foxglove's PackedElementField numeric types.
enum class NumericType : int {
  kUint8 = 1,
  kInt8 = 2,
  kUint16 = 3,
  kInt16 = 4,
  kUint32 = 5,
  kInt32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

// One layer of a north-up raster (the orientation of msg::MapLayers: x east, y north, row 0
// south, row-major), as a single-field foxglove.Grid: the pose is the south-west corner of cell
// (0, 0) with no rotation, so Foxglove's row-major (y-major) data order is the raster's own.
struct GridLayer {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  double origin_x_m = 0.0;  // western edge of column 0
  double origin_y_m = 0.0;  // southern edge of row 0
  double cell_size_m = 0.0;
  int columns = 0;
  int rows = 0;
  std::string field_name;  // "cost", "confidence", "elevation_cm"...
  NumericType type = NumericType::kUint8;
  std::span<const std::byte> cells;  // columns * rows elements of `type`, little-endian
};
// Empty when `cells` does not hold columns * rows elements.
std::string grid_json(const GridLayer& layer);

std::string compressed_image_json(std::int64_t stamp_ns, std::string_view frame_id,
                                  std::string_view format, std::span<const std::uint8_t> data);

struct Pose2d {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from x
};
std::string pose_in_frame_json(std::int64_t stamp_ns, std::string_view frame_id, const Pose2d& p);
std::string poses_in_frame_json(std::int64_t stamp_ns, std::string_view frame_id,
                                std::span<const Pose2d> poses);

struct Transform2d {
  std::int64_t stamp_ns = 0;
  std::string parent;
  std::string child;
  Pose2d pose;  // the child's origin and heading in the parent frame
};
std::string frame_transforms_json(std::span<const Transform2d> transforms);

// Foxglove's LogLevel.
enum class LogLevel : int { kDebug = 1, kInfo = 2, kWarning = 3, kError = 4, kFatal = 5 };
std::string log_json(std::int64_t stamp_ns, LogLevel level, std::string_view message,
                     std::string_view name);

}  // namespace traverse::ocu
