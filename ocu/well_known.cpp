#include "ocu/well_known.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace traverse::ocu {
namespace {

using Json = nlohmann::ordered_json;

std::string dump(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// --- schema pieces ------------------------------------------------------------------------------
Json number(const char* description) {
  return Json{{"type", "number"}, {"description", description}};
}

Json time_schema(const char* description) {
  return Json{{"type", "object"},
              {"title", "time"},
              {"properties",
               {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}},
              {"description", description}};
}

Json vector3_schema(const char* description) {
  return Json{{"title", "foxglove.Vector3"},
              {"description", description},
              {"type", "object"},
              {"properties",
               {{"x", number("x coordinate length")},
                {"y", number("y coordinate length")},
                {"z", number("z coordinate length")}}}};
}

Json quaternion_schema(const char* description) {
  return Json{{"title", "foxglove.Quaternion"},
              {"description", description},
              {"type", "object"},
              {"properties",
               {{"x", number("x value")},
                {"y", number("y value")},
                {"z", number("z value")},
                {"w", number("w value")}}}};
}

Json pose_schema(const char* description) {
  return Json{
      {"title", "foxglove.Pose"},
      {"description", description},
      {"type", "object"},
      {"properties",
       {{"position", vector3_schema("Point denoting position in 3D space")},
        {"orientation", quaternion_schema("Quaternion denoting orientation in 3D space")}}}};
}

Json string_schema(const char* description) {
  return Json{{"type", "string"}, {"description", description}};
}

Json bytes_schema(const char* description) {
  return Json{{"type", "string"}, {"contentEncoding", "base64"}, {"description", description}};
}

Json enum_schema(const char* title, const char* description,
                 std::initializer_list<std::pair<const char*, int>> values) {
  Json one_of = Json::array();
  for (const auto& [name, value] : values)
    one_of.push_back(Json{{"title", name}, {"const", value}});
  return Json{{"title", title}, {"description", description}, {"oneOf", one_of}};
}

Json message_schema(const char* title, const char* description, Json properties) {
  return Json{{"title", title},
              {"description", description},
              {"type", "object"},
              {"properties", std::move(properties)}};
}

// --- values -------------------------------------------------------------------------------------
Json time_value(std::int64_t stamp_ns) {
  if (stamp_ns < 0)
    stamp_ns = 0;  // the schema's sec is unsigned; a stamp before the clock's epoch is none
  return Json{{"sec", stamp_ns / 1'000'000'000}, {"nsec", stamp_ns % 1'000'000'000}};
}

Json pose_value(const Pose2d& p) {
  return Json{{"position", {{"x", p.x_m}, {"y", p.y_m}, {"z", 0.0}}},
              {"orientation",
               {{"x", 0.0},
                {"y", 0.0},
                {"z", std::sin(p.yaw_rad / 2.0)},
                {"w", std::cos(p.yaw_rad / 2.0)}}}};
}

int element_size(NumericType type) {
  switch (type) {
    case NumericType::kUint8:
    case NumericType::kInt8:
      return 1;
    case NumericType::kUint16:
    case NumericType::kInt16:
      return 2;
    case NumericType::kUint32:
    case NumericType::kInt32:
    case NumericType::kFloat32:
      return 4;
    case NumericType::kFloat64:
      return 8;
  }
  return 1;
}

}  // namespace

std::string base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) |
                            std::uint32_t{bytes[i + 2]};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::uint32_t{bytes[i]} << 16;
    if (rest == 2)
      v |= std::uint32_t{bytes[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string compressed_image_schema() {
  return dump(message_schema(kCompressedImageName, "A compressed image",
                             {{"timestamp", time_schema("Timestamp of image")},
                              {"frame_id", string_schema("Frame of reference for the image")},
                              {"data", bytes_schema("Compressed image data")},
                              {"format", string_schema("Image format: jpeg, png, webp")}}));
}

std::string grid_schema() {
  const Json field = Json{
      {"title", "foxglove.PackedElementField"},
      {"description", "A field present within each element in a byte array of packed elements."},
      {"type", "object"},
      {"properties",
       {{"name", string_schema("Name of the field")},
        {"offset",
         {{"type", "integer"}, {"minimum", 0}, {"description", "Byte offset from start of data"}}},
        {"type", enum_schema("foxglove.NumericType", "Type of data in the field (little-endian)",
                             {{"UNKNOWN", 0},
                              {"UINT8", 1},
                              {"INT8", 2},
                              {"UINT16", 3},
                              {"INT16", 4},
                              {"UINT32", 5},
                              {"INT32", 6},
                              {"FLOAT32", 7},
                              {"FLOAT64", 8}})}}}};
  const Json cell_size = Json{
      {"title", "foxglove.Vector2"},
      {"description", "Size of single grid cell along x and y axes"},
      {"type", "object"},
      {"properties", {{"x", number("x coordinate length")}, {"y", number("y coordinate length")}}}};
  const auto count = [](const char* description) {
    return Json{{"type", "integer"}, {"minimum", 0}, {"description", description}};
  };
  return dump(message_schema(
      kGridName, "A 2D grid of data",
      {{"timestamp", time_schema("Timestamp of grid")},
       {"frame_id", string_schema("Frame of reference")},
       {"pose", pose_schema("Origin of the grid's corner relative to the frame of reference")},
       {"column_count", count("Number of grid columns")},
       {"cell_size", cell_size},
       {"row_stride", count("Number of bytes between rows in data")},
       {"cell_stride", count("Number of bytes between cells within a row in data")},
       {"fields", {{"type", "array"}, {"items", field}, {"description", "Fields in data"}}},
       {"data", bytes_schema("Grid cell data, interpreted using fields, in row-major (y-major) "
                             "order")}}));
}

std::string pose_in_frame_schema() {
  return dump(message_schema(kPoseInFrameName, "A timestamped pose in a named coordinate frame",
                             {{"timestamp", time_schema("Timestamp of pose")},
                              {"frame_id", string_schema("Frame of reference for pose position "
                                                         "and orientation")},
                              {"pose", pose_schema("Pose in 3D space")}}));
}

std::string poses_in_frame_schema() {
  return dump(message_schema(
      kPosesInFrameName, "An array of timestamped poses in a named coordinate frame",
      {{"timestamp", time_schema("Timestamp of pose")},
       {"frame_id", string_schema("Frame of reference for pose position and orientation")},
       {"poses",
        {{"type", "array"},
         {"items", pose_schema("Pose in 3D space")},
         {"description", "Poses"}}}}));
}

std::string frame_transforms_schema() {
  const Json transform = message_schema(
      "foxglove.FrameTransform", "A transform between two reference frames in 3D space",
      {{"timestamp", time_schema("Timestamp of transform")},
       {"parent_frame_id", string_schema("Name of the parent frame")},
       {"child_frame_id", string_schema("Name of the child frame")},
       {"translation", vector3_schema("Translation component of the transform")},
       {"rotation", quaternion_schema("Rotation component of the transform")}});
  return dump(message_schema(
      kFrameTransformsName, "An array of FrameTransform messages",
      {{"transforms",
        {{"type", "array"}, {"items", transform}, {"description", "Array of transforms"}}}}));
}

std::string log_schema() {
  return dump(message_schema(
      kLogName, "A log message",
      {{"timestamp", time_schema("Timestamp of log message")},
       {"level", enum_schema("foxglove.LogLevel", "Log level",
                             {{"UNKNOWN", 0},
                              {"DEBUG", 1},
                              {"INFO", 2},
                              {"WARNING", 3},
                              {"ERROR", 4},
                              {"FATAL", 5}})},
       {"message", string_schema("Log message")},
       {"name", string_schema("Process or node name")},
       {"file", string_schema("Filename")},
       {"line",
        {{"type", "integer"}, {"minimum", 0}, {"description", "Line number in the file"}}}}));
}

std::string grid_json(const GridLayer& layer) {
  const int size = element_size(layer.type);
  if (layer.columns <= 0 || layer.rows <= 0 ||
      layer.cells.size() != static_cast<std::size_t>(layer.columns) *
                                static_cast<std::size_t>(layer.rows) *
                                static_cast<std::size_t>(size))
    return {};
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(layer.cells.data());
  Json j = {{"timestamp", time_value(layer.stamp_ns)},
            {"frame_id", layer.frame_id},
            {"pose", pose_value(Pose2d{layer.origin_x_m, layer.origin_y_m, 0.0})},
            {"column_count", layer.columns},
            {"cell_size", {{"x", layer.cell_size_m}, {"y", layer.cell_size_m}}},
            {"row_stride", layer.columns * size},
            {"cell_stride", size},
            {"fields", Json::array({Json{{"name", layer.field_name},
                                         {"offset", 0},
                                         {"type", static_cast<int>(layer.type)}}})},
            {"data", base64(std::span<const std::uint8_t>(bytes, layer.cells.size()))}};
  return dump(j);
}

std::string compressed_image_json(std::int64_t stamp_ns, std::string_view frame_id,
                                  std::string_view format, std::span<const std::uint8_t> data) {
  return dump(Json{{"timestamp", time_value(stamp_ns)},
                   {"frame_id", frame_id},
                   {"data", base64(data)},
                   {"format", format}});
}

std::string pose_in_frame_json(std::int64_t stamp_ns, std::string_view frame_id, const Pose2d& p) {
  return dump(
      Json{{"timestamp", time_value(stamp_ns)}, {"frame_id", frame_id}, {"pose", pose_value(p)}});
}

std::string poses_in_frame_json(std::int64_t stamp_ns, std::string_view frame_id,
                                std::span<const Pose2d> poses) {
  Json list = Json::array();
  for (const Pose2d& p : poses)
    list.push_back(pose_value(p));
  return dump(Json{{"timestamp", time_value(stamp_ns)}, {"frame_id", frame_id}, {"poses", list}});
}

std::string frame_transforms_json(std::span<const Transform2d> transforms) {
  Json list = Json::array();
  for (const Transform2d& t : transforms) {
    const Json pose = pose_value(t.pose);
    list.push_back(Json{{"timestamp", time_value(t.stamp_ns)},
                        {"parent_frame_id", t.parent},
                        {"child_frame_id", t.child},
                        {"translation", pose["position"]},
                        {"rotation", pose["orientation"]}});
  }
  return dump(Json{{"transforms", list}});
}

std::string log_json(std::int64_t stamp_ns, LogLevel level, std::string_view message,
                     std::string_view name) {
  return dump(Json{{"timestamp", time_value(stamp_ns)},
                   {"level", static_cast<int>(level)},
                   {"message", message},
                   {"name", name},
                   {"file", ""},
                   {"line", 0}});
}

}  // namespace traverse::ocu
