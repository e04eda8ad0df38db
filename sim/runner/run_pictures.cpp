#include "sim/runner/run_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "mapping/cost/cost.hpp"

namespace traverse::runner {
namespace {

cv::Vec3b colour_of(std::uint8_t cost) {
  if (cost == mapping::kCostLethal)
    return {0, 0, 0};
  if (cost == mapping::kCostUnknown || cost > mapping::kCostMaxTraversable)
    return {150, 150, 150};
  // 0 green -> 125 yellow -> 250 red (BGR).
  const double f = static_cast<double>(cost) / mapping::kCostMaxTraversable;
  const double g = f < 0.5 ? 200.0 : 200.0 * (1.0 - f) * 2.0;
  const double r = f < 0.5 ? 255.0 * f * 2.0 : 255.0;
  return {40, static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(r)};
}

}  // namespace

bool write_cost_picture(const std::string& path, const CostPicture& map,
                        std::span<const PicturePath> paths, std::span<const PictureMark> marks,
                        const std::string& title, int min_pixels_per_cell, std::string& error) {
  if (map.cols <= 0 || map.rows <= 0 ||
      map.cells.size() < static_cast<std::size_t>(map.cols) * map.rows) {
    error = path + ": empty map";
    return false;
  }
  const int scale = std::max(1, min_pixels_per_cell);
  const int banner = 18;
  cv::Mat image(map.rows * scale + banner, map.cols * scale, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int row = 0; row < map.rows; ++row) {
    const int image_row = map.row0_south ? map.rows - 1 - row : row;
    for (int col = 0; col < map.cols; ++col) {
      const cv::Vec3b c = colour_of(map.cells[static_cast<std::size_t>(row) * map.cols + col]);
      cv::rectangle(image, cv::Rect(col * scale, banner + image_row * scale, scale, scale),
                    cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    }
  }
  const auto to_pixel = [&](double x, double y) {
    const double u = (x - map.origin_x) / map.cell_m * scale;
    const double v = map.row0_south ? (map.rows - (y - map.origin_y) / map.cell_m) * scale
                                    : (map.origin_y - y) / map.cell_m * scale;
    return cv::Point(static_cast<int>(std::lround(u)), banner + static_cast<int>(std::lround(v)));
  };
  for (const PicturePath& p : paths) {
    std::vector<cv::Point> points;
    points.reserve(p.points.size());
    for (const auto& xy : p.points)
      points.push_back(to_pixel(xy[0], xy[1]));
    if (points.size() >= 2)
      cv::polylines(image, points, false, cv::Scalar(p.bgr[0], p.bgr[1], p.bgr[2]), p.thickness,
                    cv::LINE_AA);
  }
  for (const PictureMark& m : marks)
    cv::circle(image, to_pixel(m.x, m.y), std::max(4, 2 * scale),
               cv::Scalar(m.bgr[0], m.bgr[1], m.bgr[2]), 2, cv::LINE_AA);
  cv::putText(image, title, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  try {
    if (!cv::imwrite(path, image)) {
      error = path + ": cannot write the PNG";
      return false;
    }
  } catch (const cv::Exception& e) {
    error = path + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace traverse::runner
