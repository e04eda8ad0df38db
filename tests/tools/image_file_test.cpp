// The tools' image reader (tools/image_file.hpp, issue 29 item 4): sizes read from the headers of
// real files, bombs and non-files refused before decoding, with the file named.
#include "tools/image_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "firmware_like/rcs/config_file.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::tools {
namespace {

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/";

std::string file_bytes(const std::string& path) {
  std::string bytes;
  rcs::ConfigError error;
  EXPECT_TRUE(rcs::read_small_file(path, kMaxImageFileBytes, "an image", bytes, error))
      << error.to_string();
  return bytes;
}

std::string encoded(const cv::Mat& image, const std::string& ext) {
  std::vector<unsigned char> buffer;
  EXPECT_TRUE(cv::imencode(ext, image, buffer));
  return std::string(buffer.begin(), buffer.end());
}

TEST(ImageSize, ReadFromTheHeaderOfEachFormat) {
  const cv::Mat image(37, 53, CV_8UC3, cv::Scalar(10, 200, 30));  // 53 wide, 37 high
  const cv::Mat grey(37, 53, CV_8UC1, cv::Scalar(99));
  for (const char* ext : {".png", ".jpg", ".ppm", ".pgm", ".bmp"}) {
    ImageSize size;
    std::string error;
    const std::string bytes = encoded(std::string(ext) == ".pgm" ? grey : image, ext);
    ASSERT_TRUE(read_image_size(bytes, size, error)) << ext << ": " << error;
    EXPECT_EQ(size.width, 53) << ext;
    EXPECT_EQ(size.height, 37) << ext;
  }
  // A real camera JPEG (EXIF and other segments before the frame header) and a real PNG.
  ImageSize size;
  std::string error;
  ASSERT_TRUE(read_image_size(file_bytes("/usr/share/doc/opencv-doc/examples/data/left01.jpg"),
                              size, error))
      << error;
  EXPECT_EQ(size.width, 640);
  EXPECT_EQ(size.height, 480);
  ASSERT_TRUE(read_image_size(file_bytes(kFixtures + "color/grass_lower_half.png"), size, error));
  EXPECT_EQ(size.width, 256);
  EXPECT_EQ(size.height, 192);
}

TEST(ImageSize, DamagedOrForeignHeadersAreRefusedWithAReason) {
  ImageSize size;
  std::string error;
  EXPECT_FALSE(read_image_size("GIF89a....", size, error));
  EXPECT_EQ(error, "not a PNG, JPEG, PNM or BMP image");
  EXPECT_FALSE(read_image_size(std::string("\x89PNG\r\n\x1a\n\0\0", 10), size, error));
  EXPECT_EQ(error, "a PNG without its IHDR header");
  EXPECT_FALSE(read_image_size(std::string("\xFF\xD8\xFF\xE0\0\x10JFIF", 10), size, error));
  EXPECT_EQ(error, "a JPEG without a frame header");
  EXPECT_FALSE(read_image_size("P5\n# no size\n", size, error));
  EXPECT_EQ(error, "a PNM header without a valid width and height");
  EXPECT_FALSE(read_image_size("P6 99999999999 2 255\n", size, error));
}

TEST(LoadImage, ABombIsRefusedBeforeDecoding) {
  test::TempDir dir;
  // A PNG whose IHDR declares 60000 x 60000 pixels (10.8 GB of RGB) in 57 bytes.
  std::string png = encoded(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), ".png");
  const unsigned char side[4] = {0x00, 0x00, 0xEA, 0x60};  // 60000 big-endian
  png.replace(16, 4, reinterpret_cast<const char*>(side), 4);
  png.replace(20, 4, reinterpret_cast<const char*>(side), 4);
  const std::string path = dir.write("bomb.png", png);
  cv::Mat out;
  std::string error;
  EXPECT_FALSE(load_image(path, cv::IMREAD_GRAYSCALE, 2048, out, error));
  EXPECT_EQ(error, path + ": 60000x60000 is larger than 2048x2048 (refused before decoding)");
}

TEST(LoadImage, NonFilesAndDamagedImagesAreRefusedNamingTheFile) {
  test::TempDir dir;
  cv::Mat out;
  std::string error;
  const std::string fifo = (dir.path() / "fifo.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(load_image(fifo, cv::IMREAD_COLOR, 2048, out, error));  // returns, never waits
  EXPECT_EQ(error, fifo + ": cannot read the image (not a regular file (a FIFO))");
  EXPECT_FALSE(load_image("/dev/zero", cv::IMREAD_COLOR, 2048, out, error));
  EXPECT_EQ(error, "/dev/zero: cannot read the image (not a regular file (a character device))");
  // A real PNG cut in half: the header says 256 x 192, the pixels are missing.
  const std::string whole = file_bytes(kFixtures + "color/grass_lower_half.png");
  const std::string cut = dir.write("cut.png", whole.substr(0, whole.size() / 2));
  EXPECT_FALSE(load_image(cut, cv::IMREAD_COLOR, 2048, out, error));
  EXPECT_EQ(error.rfind(cut + ": cannot read the image (", 0), 0u) << error;
  // The whole file decodes to its known size.
  const std::string good = dir.write("good.png", whole);
  ASSERT_TRUE(load_image(good, cv::IMREAD_COLOR, 2048, out, error)) << error;
  EXPECT_EQ(out.cols, 256);
  EXPECT_EQ(out.rows, 192);
  EXPECT_EQ(out.channels(), 3);
}

}  // namespace
}  // namespace traverse::tools
