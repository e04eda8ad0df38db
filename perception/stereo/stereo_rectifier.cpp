#include "perception/stereo/stereo_rectifier.hpp"

#include "firmware_like/rcs/config_file.hpp"
#include "perception/rectify/stereo_calibration.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace traverse::perception {

struct StereoRectifier::Impl {
  cv::Size size;
  int type = CV_8UC1;
  cv::Mat map1[2];  // CV_16SC2: integer source coordinates
  cv::Mat map2[2];  // CV_16UC1: interpolation table indices
  cv::Mat out[2];
  CameraModel camera;
  double q[16] = {};
  bool ready = false;
};

namespace {

// Bilinear remap with OpenCV's fixed-point maps (CV_16SC2 integer source pixel, CV_16UC1 index
// of the 1/32-pixel fraction: fy * 32 + fx). Ours, because cv::remap in OpenCV 4.6 allocates
// two block buffers (about 96 KB) on every call. Samples outside the source count as 0, like
// BORDER_CONSTANT. Weights are exact products of the 1/32 fractions, so results may differ from
// cv::remap's rounded weight tables by one grey level.
void remap_bilinear(const ImageView& src, const cv::Mat& map1, const cv::Mat& map2, cv::Mat& dst) {
  const int channels = src.channels;
  const int w = src.width;
  const int h = src.height;
  for (int y = 0; y < dst.rows; ++y) {
    const std::int16_t* xy = map1.ptr<std::int16_t>(y);
    const std::uint16_t* frac = map2.ptr<std::uint16_t>(y);
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < dst.cols; ++x) {
      const int sx = xy[2 * x];
      const int sy = xy[2 * x + 1];
      const int fx = frac[x] & 31;
      const int fy = (frac[x] >> 5) & 31;
      const int w00 = (32 - fx) * (32 - fy), w01 = fx * (32 - fy);
      const int w10 = (32 - fx) * fy, w11 = fx * fy;
      std::uint8_t* o = out + x * channels;
      if (sx >= 0 && sy >= 0 && sx + 1 < w && sy + 1 < h) {
        const std::uint8_t* p0 =
            src.data + static_cast<std::ptrdiff_t>(sy) * src.stride + sx * channels;
        const std::uint8_t* p1 = p0 + src.stride;
        for (int c = 0; c < channels; ++c) {
          const int v = w00 * p0[c] + w01 * p0[c + channels] + w10 * p1[c] + w11 * p1[c + channels];
          o[c] = static_cast<std::uint8_t>((v + 512) >> 10);
        }
        continue;
      }
      for (int c = 0; c < channels; ++c) {
        auto at = [&](int px, int py) -> int {
          if (px < 0 || py < 0 || px >= w || py >= h)
            return 0;
          return src.data[static_cast<std::ptrdiff_t>(py) * src.stride + px * channels + c];
        };
        const int v = w00 * at(sx, sy) + w01 * at(sx + 1, sy) + w10 * at(sx, sy + 1) +
                      w11 * at(sx + 1, sy + 1);
        o[c] = static_cast<std::uint8_t>((v + 512) >> 10);
      }
    }
  }
}

bool read_matrix(const cv::FileStorage& fs, const char* name, int rows, int cols, cv::Mat& out,
                 std::string& why) {
  fs[name] >> out;
  if (out.empty()) {
    why = std::string("missing matrix ") + name;
    return false;
  }
  // rows < 0: any shape, checked by the caller.
  if (rows > 0 && static_cast<int>(out.total()) != rows * cols) {
    why = std::string("matrix ") + name + " must be " + std::to_string(rows) + "x" +
          std::to_string(cols) + " (got " + std::to_string(out.rows) + "x" +
          std::to_string(out.cols) + ")";
    return false;
  }
  out.convertTo(out, CV_64F);
  return true;
}

bool read_distortion(const cv::FileStorage& fs, const char* name, cv::Mat& out, std::string& why) {
  if (!read_matrix(fs, name, -1, -1, out, why))
    return false;
  const int n = static_cast<int>(out.total());
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    why = std::string("matrix ") + name + " must have 4, 5, 8, 12 or 14 coefficients (got " +
          std::to_string(n) + ")";
    return false;
  }
  return true;
}

}  // namespace

StereoRectifier::StereoRectifier() : impl_(std::make_unique<Impl>()) {}
StereoRectifier::~StereoRectifier() = default;

bool StereoRectifier::open(const std::string& path, const RectifierOptions& options,
                           std::string& error) {
  cv::setNumThreads(0);
  *impl_ = Impl{};
  if (options.channels != 1 && options.channels != 3) {
    error = path + ": channels must be 1 or 3";
    return false;
  }
  // FileStorage opens the file itself and would wait on a FIFO or read /dev/zero forever.
  rcs::ConfigError file_error;
  if (!rcs::check_regular_file(path, rectify::kMaxCalibrationFileBytes, "a calibration file",
                               file_error)) {
    error = path + ": cannot open calibration file (" + file_error.reason + ")";
    return false;
  }
  std::string why;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) {
      error = path + ": cannot open calibration file";
      return false;
    }
    cv::Mat m1, d1, m2, d2, r, t;
    if (!read_matrix(fs, "M1", 3, 3, m1, why) || !read_distortion(fs, "D1", d1, why) ||
        !read_matrix(fs, "M2", 3, 3, m2, why) || !read_distortion(fs, "D2", d2, why) ||
        !read_matrix(fs, "R", -1, -1, r, why) || !read_matrix(fs, "T", 3, 1, t, why)) {
      error = path + ": " + why;
      return false;
    }
    if (r.total() == 3) {
      cv::Mat rotation;
      cv::Rodrigues(r, rotation);
      r = rotation;
    } else if (r.total() != 9) {
      error = path + ": matrix R must be 3x3 or a 3-element rotation vector";
      return false;
    }
    int width = 0, height = 0;
    fs["image_width"] >> width;
    fs["image_height"] >> height;
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
      error = path + ": image_width and image_height must be given, 1..8192";
      return false;
    }
    Impl& s = *impl_;
    s.size = cv::Size(width, height);
    s.type = options.channels == 1 ? CV_8UC1 : CV_8UC3;
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(m1, d1, m2, d2, s.size, r.reshape(1, 3), t.reshape(1, 3), r1, r2, p1, p2, q,
                      cv::CALIB_ZERO_DISPARITY, options.alpha, s.size);
    cv::initUndistortRectifyMap(m1, d1, r1, p1, s.size, CV_16SC2, s.map1[0], s.map2[0]);
    cv::initUndistortRectifyMap(m2, d2, r2, p2, s.size, CV_16SC2, s.map1[1], s.map2[1]);
    s.out[0].create(s.size, s.type);
    s.out[1].create(s.size, s.type);
    s.out[0].setTo(0);
    s.out[1].setTo(0);
    s.camera.focal_px = p1.at<double>(0, 0);
    s.camera.cx = p1.at<double>(0, 2);
    s.camera.cy = p1.at<double>(1, 2);
    // P2(0,3) = Tx * f with Tx the right camera's x in the rectified left frame (negative).
    s.camera.baseline_m = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
    for (int i = 0; i < 16; ++i)
      s.q[i] = q.at<double>(i / 4, i % 4);
    s.ready = true;
  } catch (const cv::Exception& e) {
    error = path + ": " + e.what();
    *impl_ = Impl{};
    return false;
  }
  return true;
}

bool StereoRectifier::ready() const {
  return impl_->ready;
}

bool StereoRectifier::rectify(const ImageView& left, const ImageView& right) {
  Impl& s = *impl_;
  if (!s.ready)
    return false;
  const ImageView* in[2] = {&left, &right};
  for (const ImageView* v : in) {
    if (v->data == nullptr || v->width != s.size.width || v->height != s.size.height ||
        v->channels != s.out[0].channels() || v->stride < v->width * v->channels) {
      return false;
    }
  }
  for (int i = 0; i < 2; ++i)
    remap_bilinear(*in[i], s.map1[i], s.map2[i], s.out[i]);
  return true;
}

namespace {
ImageView view_of(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0]), m.channels()};
}
GreyView grey_of(const cv::Mat& m) {
  if (m.empty() || m.channels() != 1)
    return {};
  return {m.data, m.cols, m.rows, static_cast<int>(m.step[0])};
}
}  // namespace

ImageView StereoRectifier::left() const {
  return view_of(impl_->out[0]);
}
ImageView StereoRectifier::right() const {
  return view_of(impl_->out[1]);
}
GreyView StereoRectifier::left_grey() const {
  return grey_of(impl_->out[0]);
}
GreyView StereoRectifier::right_grey() const {
  return grey_of(impl_->out[1]);
}
int StereoRectifier::width() const {
  return impl_->size.width;
}
int StereoRectifier::height() const {
  return impl_->size.height;
}
CameraModel StereoRectifier::camera() const {
  return impl_->camera;
}
const double* StereoRectifier::q() const {
  return impl_->q;
}

}  // namespace traverse::perception
