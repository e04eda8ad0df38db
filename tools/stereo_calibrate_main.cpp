// traverse_stereo_calibrate: the offline step that writes the file StereoRectifier reads
// (docs/stereo.md). Chessboard pairs in, OpenCV FileStorage out: M1 D1 M2 D2 R T E F, the image
// size and the RMS reprojection error. Follows OpenCV's samples/cpp/stereo_calib.cpp: each camera
// is calibrated on its own first, then the pair with the intrinsics fixed.
//
//   traverse_stereo_calibrate OUT.yml COLS ROWS SQUARE IMAGE_LIST.xml
//
// IMAGE_LIST.xml is stereo_calib.xml's format (left, right, left, right, ... relative to the
// list's folder); COLS x ROWS are the board's inner corners; SQUARE is the square size, which sets
// the unit of T and so of every range computed from it.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "traverse_stereo_calibrate: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6)
    return fail("usage: traverse_stereo_calibrate OUT.yml COLS ROWS SQUARE IMAGE_LIST.xml");
  cv::setNumThreads(0);
  const std::string out_path = argv[1];
  const cv::Size board(std::atoi(argv[2]), std::atoi(argv[3]));
  const float square = std::strtof(argv[4], nullptr);
  const std::string list_path = argv[5];
  if (board.width < 2 || board.height < 2 || !(square > 0.0F))
    return fail("bad board size or square size");

  cv::FileStorage list(list_path, cv::FileStorage::READ);
  if (!list.isOpened())
    return fail(list_path + ": cannot open");
  std::vector<std::string> names;
  for (const cv::FileNode& n : list.getFirstTopLevelNode())
    names.push_back(static_cast<std::string>(n));
  if (names.size() < 6 || names.size() % 2 != 0)
    return fail(list_path + ": need an even number of images, at least three pairs");
  const std::string folder = list_path.substr(0, list_path.find_last_of('/') + 1);

  std::vector<cv::Point3f> board_points;
  for (int y = 0; y < board.height; ++y)
    for (int x = 0; x < board.width; ++x)
      board_points.emplace_back(static_cast<float>(x) * square, static_cast<float>(y) * square,
                                0.0F);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> corners[2];
  cv::Size size;
  for (std::size_t i = 0; i + 1 < names.size(); i += 2) {
    std::vector<cv::Point2f> found[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      const std::string path = folder + names[i + static_cast<std::size_t>(k)];
      const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
      if (image.empty())
        return fail(path + ": cannot read");
      if (size.area() == 0)
        size = image.size();
      if (image.size() != size)
        return fail(path + ": size differs from the first image");
      ok = cv::findChessboardCorners(image, board, found[k],
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok) {
        cv::cornerSubPix(
            image, found[k], cv::Size(11, 11), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
      }
    }
    if (!ok) {
      std::printf("skipped pair %s %s (board not found in both)\n", names[i].c_str(),
                  names[i + 1].c_str());
      continue;
    }
    object.push_back(board_points);
    corners[0].push_back(found[0]);
    corners[1].push_back(found[1]);
  }
  if (object.size() < 3)
    return fail("fewer than three usable pairs");

  cv::Mat m[2], d[2];
  std::vector<cv::Mat> rvecs, tvecs;
  double single_rms[2];
  for (int k = 0; k < 2; ++k) {
    single_rms[k] = cv::calibrateCamera(object, corners[k], size, m[k], d[k], rvecs, tvecs);
  }
  cv::Mat r, t, e, f;
  const double rms = cv::stereoCalibrate(object, corners[0], corners[1], m[0], d[0], m[1], d[1],
                                         size, r, t, e, f, cv::CALIB_FIX_INTRINSIC);
  cv::FileStorage out(out_path, cv::FileStorage::WRITE);
  if (!out.isOpened())
    return fail(out_path + ": cannot write");
  out << "image_width" << size.width << "image_height" << size.height;
  out << "M1" << m[0] << "D1" << d[0] << "M2" << m[1] << "D2" << d[1];
  out << "R" << r << "T" << t << "E" << e << "F" << f;
  out << "pairs" << static_cast<int>(object.size()) << "square_size" << square;
  out << "rms_left" << single_rms[0] << "rms_right" << single_rms[1] << "rms_stereo" << rms;
  std::printf("%zu pairs, rms left %.3f right %.3f stereo %.3f px -> %s\n", object.size(),
              single_rms[0], single_rms[1], rms, out_path.c_str());
  return 0;
}
