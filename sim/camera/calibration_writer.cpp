#include "sim/camera/calibration_writer.hpp"

#include <opencv2/core.hpp>

namespace traverse::sim {

bool write_stereo_calibration(const CameraRig& rig, std::size_t eye, const std::string& path,
                              std::string& error) {
  if (eye >= kEyeCount) {
    error = path + ": eye " + std::to_string(eye) + " does not exist";
    return false;
  }
  const CameraRigConfig& c = rig.config();
  const double f = rig.focal_px();
  const cv::Mat m = (cv::Mat_<double>(3, 3) << f, 0.0, rig.cx(), 0.0, f, rig.cy(), 0.0, 0.0, 1.0);
  const cv::Mat d = (cv::Mat_<double>(1, 5) << c.k1, c.k2, 0.0, 0.0, 0.0);
  // Both cameras of an eye share the orientation; the right one sits a baseline along the left
  // one's optical +x (its right), so a left-frame point has x - B in the right frame.
  const cv::Mat r = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat t = (cv::Mat_<double>(3, 1) << -c.eyes[eye].baseline_m, 0.0, 0.0);
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      error = path + ": cannot open for writing";
      return false;
    }
    fs << "image_width" << c.width;
    fs << "image_height" << c.height;
    fs << "M1" << m << "D1" << d << "M2" << m << "D2" << d << "R" << r << "T" << t;
    fs << "eye" << c.eyes[eye].name;
    fs << "source"
       << "traverse simulator (sim/camera/calibration_writer)";
    fs.release();
  } catch (const cv::Exception& e) {
    error = path + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace traverse::sim
