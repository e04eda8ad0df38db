#include "perception/rectify/map_rectify_stage.hpp"

#include <cstddef>
#include <cstring>

namespace traverse::perception {

void remap_grey(const GreyView& src, const rectify::RectifyMap& map, std::uint8_t* out) {
  const int w = src.width;
  const int h = src.height;
  constexpr int kMask = rectify::kInterTabSize - 1;
  constexpr int kOne = rectify::kInterTabSize;
  for (int y = 0; y < map.height; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(map.width);
    const std::int16_t* xy = map.xy.get() + 2 * row;
    const std::uint16_t* frac = map.fraction.get() + row;
    std::uint8_t* o = out + row;
    for (int x = 0; x < map.width; ++x) {
      const int sx = xy[2 * x];
      const int sy = xy[2 * x + 1];
      const int fx = frac[x] & kMask;
      const int fy = (frac[x] >> rectify::kInterBits) & kMask;
      const int w00 = (kOne - fx) * (kOne - fy), w01 = fx * (kOne - fy);
      const int w10 = (kOne - fx) * fy, w11 = fx * fy;
      int v = 0;
      if (sx >= 0 && sy >= 0 && sx + 1 < w && sy + 1 < h) {
        const std::uint8_t* p0 = src.data + static_cast<std::ptrdiff_t>(sy) * src.stride + sx;
        const std::uint8_t* p1 = p0 + src.stride;
        v = w00 * p0[0] + w01 * p0[1] + w10 * p1[0] + w11 * p1[1];
      } else {
        auto at = [&](int px, int py) -> int {
          if (px < 0 || py < 0 || px >= w || py >= h)
            return 0;
          return src.data[static_cast<std::ptrdiff_t>(py) * src.stride + px];
        };
        v = w00 * at(sx, sy) + w01 * at(sx + 1, sy) + w10 * at(sx, sy + 1) +
            w11 * at(sx + 1, sy + 1);
      }
      // The weights sum to 32 * 32 = 1024: round and drop the 10 fraction bits.
      o[x] = static_cast<std::uint8_t>((v + 512) >> 10);
    }
  }
}

void MapRectifyStage::build(const rectify::StereoCalibration& calibration, double alpha) {
  width_ = calibration.width;
  height_ = calibration.height;
  rectification_ = rectify::stereo_rectify(calibration, alpha);
  const std::size_t pixels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  identity_ = true;
  for (int side = 0; side < 2; ++side) {
    rectify::RectifyMap& map = maps_[side];
    rectify::build_rectify_map(calibration, rectification_, side, map);
    out_[side] = std::make_unique<std::uint8_t[]>(pixels);
    std::memset(out_[side].get(), 0, pixels);
    for (std::size_t i = 0; i < pixels && identity_; ++i) {
      const std::size_t u = i % static_cast<std::size_t>(width_);
      const std::size_t v = i / static_cast<std::size_t>(width_);
      identity_ = map.fraction[i] == 0 && static_cast<std::size_t>(map.xy[2 * i]) == u &&
                  static_cast<std::size_t>(map.xy[2 * i + 1]) == v;
    }
  }
  ready_ = true;
}

bool MapRectifyStage::open(const std::string& path, rectify::CalibrationError& error,
                           double alpha) {
  ready_ = false;
  rectify::StereoCalibration calibration;
  if (!rectify::load_stereo_calibration(path, calibration, error))
    return false;
  build(calibration, alpha);
  return true;
}

bool MapRectifyStage::rectify(const GreyView& left, const GreyView& right) {
  if (!ready_)
    return false;
  for (const GreyView* v : {&left, &right}) {
    if (v->data == nullptr || v->width != width_ || v->height != height_ || v->stride < v->width)
      return false;
  }
  remap_grey(left, maps_[0], out_[0].get());
  remap_grey(right, maps_[1], out_[1].get());
  return true;
}

GreyView MapRectifyStage::left() const {
  if (!ready_)
    return {};
  return {out_[0].get(), width_, height_, width_};
}

GreyView MapRectifyStage::right() const {
  if (!ready_)
    return {};
  return {out_[1].get(), width_, height_, width_};
}

bool load_rectified_camera(const std::string& path, CameraModel& out,
                           rectify::CalibrationError& error, double alpha) {
  rectify::StereoCalibration calibration;
  if (!rectify::load_stereo_calibration(path, calibration, error))
    return false;
  out = rectify::rectified_camera(rectify::stereo_rectify(calibration, alpha));
  return true;
}

}  // namespace traverse::perception
