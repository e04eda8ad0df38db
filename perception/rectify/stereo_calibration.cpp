#include "perception/rectify/stereo_calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <vector>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::perception::rectify {
namespace {

// Matrices larger than this in either dimension are not part of a stereo calibration (E and F
// are 3x3, a distortion vector 1x14); the limit keeps a damaged file from asking for much.
constexpr int kMaxMatrixSide = 16;

struct Matrix {
  int line = 0;  // of the key
  int rows = 0;
  int cols = 0;
  std::vector<double> data;
};

// One top-level entry: a scalar (its text) or an !!opencv-matrix.
struct Entry {
  std::string key;
  int line = 0;
  bool is_matrix = false;
  std::string scalar;
  Matrix matrix;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// "key: rest" with a plain key; false when the line is not one.
bool split_key(std::string_view line, std::string_view& key, std::string_view& rest) {
  std::size_t i = 0;
  while (i < line.size() && is_key_char(line[i]))
    ++i;
  if (i == 0 || i >= line.size() || line[i] != ':')
    return false;
  key = line.substr(0, i);
  rest = trim(line.substr(i + 1));
  return true;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  bool fail(int line, std::string reason) {
    error_ = CalibrationError{source_, line, std::move(reason)};
    return false;
  }
  const CalibrationError& error() const { return error_; }
  int last_line() const { return line_count_; }

  bool parse(std::vector<Entry>& entries) {
    std::vector<std::string_view> lines;
    for (std::size_t start = 0; start <= text_.size();) {
      const std::size_t end = std::min(text_.find('\n', start), text_.size());
      lines.push_back(text_.substr(start, end - start));
      start = end + 1;
    }
    // A missing key is reported at the last line that has text.
    line_count_ = static_cast<int>(lines.size());
    while (line_count_ > 1 && trim(lines[static_cast<std::size_t>(line_count_ - 1)]).empty())
      --line_count_;
    std::size_t i = 0;
    // The header FileStorage writes: "%YAML:1.0" (or "%YAML 1.0") and "---".
    while (i < lines.size() && trim(lines[i]).empty())
      ++i;
    if (i < lines.size() && trim(lines[i]).starts_with("<?xml"))
      return parse_xml(entries);
    if (i >= lines.size() || !trim(lines[i]).starts_with("%YAML"))
      return fail(static_cast<int>(std::min(i, lines.size() - 1)) + 1,
                  "not an OpenCV YAML calibration (expected the \"%YAML:1.0\" header)");
    ++i;
    for (; i < lines.size(); ++i) {
      const int line_no = static_cast<int>(i) + 1;
      const std::string_view raw = lines[i];
      const std::string_view line = trim(raw);
      if (line.empty() || line.front() == '#' || line == "---")
        continue;
      if (raw.front() == ' ' || raw.front() == '\t') {
        // The body of the previous entry: a matrix's fields, or what we skip (a nested map or
        // sequence of a key we do not read).
        if (!entries.empty() && entries.back().is_matrix && !matrix_done_) {
          if (!matrix_field(line, line_no, entries.back().matrix, lines, i))
            return false;
        }
        continue;
      }
      if (!entries.empty() && entries.back().is_matrix && !check_matrix(entries.back()))
        return false;
      std::string_view key, rest;
      if (!split_key(line, key, rest))
        return fail(line_no, "expected \"key: value\" (a FileStorage YAML entry)");
      for (const Entry& e : entries) {
        if (e.key == key)
          return fail(line_no, "key '" + std::string(key) + "' given twice (first on line " +
                                   std::to_string(e.line) + ")");
      }
      Entry entry;
      entry.key = std::string(key);
      entry.line = line_no;
      if (rest.starts_with("!!opencv-matrix")) {
        entry.is_matrix = true;
        entry.matrix.line = line_no;
        matrix_done_ = false;
        have_rows_ = have_cols_ = have_dt_ = have_data_ = false;
      } else {
        entry.scalar = std::string(rest);
      }
      entries.push_back(std::move(entry));
    }
    if (!entries.empty() && entries.back().is_matrix && !check_matrix(entries.back()))
      return false;
    return true;
  }

 private:
  int line_at(std::size_t pos) const {
    return 1 + static_cast<int>(std::count(
                   text_.begin(),
                   text_.begin() + static_cast<std::ptrdiff_t>(std::min(pos, text_.size())), '\n'));
  }

  // FileStorage's XML form: <opencv_storage>, then one element per key; a matrix is
  // <M1 type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>...</data></M1>.
  // Only what FileStorage writes: no CDATA, no entities, no nesting of a key inside itself.
  bool parse_xml(std::vector<Entry>& entries) {
    const std::size_t root = text_.find("<opencv_storage>");
    if (root == std::string_view::npos)
      return fail(1, "an XML file without <opencv_storage> (not written by cv::FileStorage)");
    std::size_t p = root + std::string_view("<opencv_storage>").size();
    for (;;) {
      p = text_.find('<', p);
      if (p == std::string_view::npos)
        return fail(line_count_, "no closing </opencv_storage>");
      if (text_.substr(p).starts_with("<!--")) {
        const std::size_t end = text_.find("-->", p);
        if (end == std::string_view::npos)
          return fail(line_at(p), "comment not closed by -->");
        p = end + 3;
        continue;
      }
      if (text_.substr(p).starts_with("</opencv_storage>"))
        return true;
      const int line_no = line_at(p);
      std::size_t q = p + 1;
      while (q < text_.size() && is_key_char(text_[q]))
        ++q;
      const std::string_view key = text_.substr(p + 1, q - p - 1);
      const std::size_t open_end = text_.find('>', q);
      if (key.empty() || open_end == std::string_view::npos)
        return fail(line_no, "expected an element <key>...</key>");
      const std::string_view attributes = text_.substr(q, open_end - q);
      const std::string close = "</" + std::string(key) + ">";
      const std::size_t close_at = text_.find(close, open_end);
      if (close_at == std::string_view::npos)
        return fail(line_no, "element <" + std::string(key) + "> not closed by " + close);
      for (const Entry& e : entries) {
        if (e.key == key)
          return fail(line_no, "key '" + std::string(key) + "' given twice (first on line " +
                                   std::to_string(e.line) + ")");
      }
      Entry entry;
      entry.key = std::string(key);
      entry.line = line_no;
      const std::size_t body = open_end + 1;
      if (attributes.find("opencv-matrix") != std::string_view::npos) {
        entry.is_matrix = true;
        entry.matrix.line = line_no;
        have_rows_ = have_cols_ = have_dt_ = have_data_ = false;
        if (!xml_matrix(body, close_at, entry.matrix))
          return false;
        entries.push_back(std::move(entry));
        if (!check_matrix(entries.back()))
          return false;
      } else {
        entry.scalar = std::string(trim(text_.substr(body, close_at - body)));
        entries.push_back(std::move(entry));
      }
      p = close_at + close.size();
    }
  }

  bool xml_matrix(std::size_t begin, std::size_t end, Matrix& m) {
    for (const char* field : {"rows", "cols", "dt", "data"}) {
      const std::string open = std::string("<") + field + ">";
      const std::string close = std::string("</") + field + ">";
      const std::size_t a = text_.find(open, begin);
      if (a == std::string_view::npos || a > end)
        continue;  // check_matrix names what is missing
      const std::size_t b = text_.find(close, a);
      if (b == std::string_view::npos || b > end)
        return fail(line_at(a), std::string("<") + field + "> not closed by " + close);
      const std::size_t from = a + open.size();
      const std::string_view value = trim(text_.substr(from, b - from));
      const int line_no = line_at(a);
      const std::string_view name(field);
      if (name == "data") {
        // The numbers run over several lines: parse each line with its own number.
        std::size_t start = from;
        while (start < b) {
          const std::size_t nl = std::min(text_.find('\n', start), b);
          if (!numbers_of(text_.substr(start, nl - start), line_at(start), m))
            return false;
          start = nl + 1;
        }
        have_data_ = true;
      } else if (!matrix_field(std::string(name) + ": " + std::string(value), line_no, m)) {
        return false;
      }
    }
    return true;
  }

  bool matrix_field(std::string_view line, int line_no, Matrix& m) {
    const std::vector<std::string_view> none;
    std::size_t i = 0;
    return matrix_field(line, line_no, m, none, i);
  }

  bool matrix_field(std::string_view line, int line_no, Matrix& m,
                    const std::vector<std::string_view>& lines, std::size_t& i) {
    std::string_view key, rest;
    if (!split_key(line, key, rest))
      return fail(line_no, "expected rows, cols, dt or data of an !!opencv-matrix");
    if (key == "rows" || key == "cols") {
      int value = 0;
      const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
      if (ec != std::errc() || end != rest.data() + rest.size() || value < 1 ||
          value > kMaxMatrixSide)
        return fail(line_no, std::string(key) + " must be an integer 1.." +
                                 std::to_string(kMaxMatrixSide) + " (got " + rcs::quoted(rest) +
                                 ")");
      (key == "rows" ? m.rows : m.cols) = value;
      (key == "rows" ? have_rows_ : have_cols_) = true;
      return true;
    }
    if (key == "dt") {
      // Element types FileStorage writes for numeric matrices: 8/16-bit integers, int, float and
      // double. Multi-channel types ("2d") are no calibration matrix.
      static constexpr std::string_view kTypes[] = {"u", "c", "w", "s", "i", "f", "d"};
      if (std::find(std::begin(kTypes), std::end(kTypes), rest) == std::end(kTypes))
        return fail(line_no, "dt must be a single-channel numeric type (d, f, i, ...), got " +
                                 rcs::quoted(rest));
      have_dt_ = true;
      return true;
    }
    if (key != "data")
      return fail(line_no, "unknown field '" + std::string(key) + "' of an !!opencv-matrix");
    if (rest.empty() || rest.front() != '[')
      return fail(line_no, "data must be a [ ... ] list");
    rest.remove_prefix(1);
    // The list runs over the following lines until "]".
    int token_line = line_no;
    std::string_view chunk = rest;
    for (;;) {
      const std::size_t close = chunk.find(']');
      const std::string_view numbers = chunk.substr(0, close);
      if (!numbers_of(numbers, token_line, m))
        return false;
      if (close != std::string_view::npos) {
        if (!trim(chunk.substr(close + 1)).empty())
          return fail(token_line, "text after the data list's \"]\"");
        break;
      }
      if (i + 1 >= lines.size())
        return fail(token_line, "data list not closed by \"]\" before the end of the file");
      ++i;
      token_line = static_cast<int>(i) + 1;
      chunk = lines[i];
      if (!chunk.empty() && chunk.front() != ' ' && chunk.front() != '\t')
        return fail(token_line, "data list not closed by \"]\"");
    }
    have_data_ = true;
    matrix_done_ = have_rows_ && have_cols_ && have_dt_;
    return true;
  }

  bool numbers_of(std::string_view s, int line_no, Matrix& m) {
    std::size_t p = 0;
    while (p < s.size()) {
      while (p < s.size() && (s[p] == ' ' || s[p] == '\t' || s[p] == ',' || s[p] == '\r'))
        ++p;
      if (p >= s.size())
        break;
      std::size_t q = p;
      while (q < s.size() && s[q] != ' ' && s[q] != '\t' && s[q] != ',' && s[q] != '\r')
        ++q;
      const std::string_view token = s.substr(p, q - p);
      if (m.data.size() >= static_cast<std::size_t>(kMaxMatrixSide * kMaxMatrixSide))
        return fail(line_no, "more numbers than a " + std::to_string(kMaxMatrixSide) + "x" +
                                 std::to_string(kMaxMatrixSide) + " matrix holds");
      double value = 0.0;
      // from_chars: locale-independent, and "1." (FileStorage's way of writing 1) parses. A
      // leading '+' is not C++'s syntax but is YAML's.
      const std::string_view digits = token.front() == '+' ? token.substr(1) : token;
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
      if (ec != std::errc() || end != digits.data() + digits.size())
        return fail(line_no, rcs::quoted(token) + " is not a number");
      if (!std::isfinite(value))
        return fail(line_no, rcs::quoted(token) + " is not finite");
      m.data.push_back(value);
      p = q;
    }
    return true;
  }

  bool check_matrix(const Entry& e) {
    const Matrix& m = e.matrix;
    if (!have_rows_ || !have_cols_ || !have_dt_ || !have_data_)
      return fail(e.line, "matrix " + e.key + " lacks " +
                              (!have_rows_   ? "rows"
                               : !have_cols_ ? "cols"
                               : !have_dt_   ? "dt"
                                             : "data"));
    if (m.data.size() != static_cast<std::size_t>(m.rows * m.cols))
      return fail(e.line, "matrix " + e.key + " is " + std::to_string(m.rows) + "x" +
                              std::to_string(m.cols) + " but has " + std::to_string(m.data.size()) +
                              " numbers");
    matrix_done_ = true;
    return true;
  }

  std::string_view text_;
  const std::string& source_;
  CalibrationError error_;
  int line_count_ = 0;
  bool matrix_done_ = true;
  bool have_rows_ = false, have_cols_ = false, have_dt_ = false, have_data_ = false;
};

const Entry* find(const std::vector<Entry>& entries, std::string_view key) {
  for (const Entry& e : entries)
    if (e.key == key)
      return &e;
  return nullptr;
}

}  // namespace

std::array<double, 9> rotation_from_vector(const std::array<double, 3>& r) {
  const double theta = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (theta < 2.220446049250313e-16)  // DBL_EPSILON, OpenCV's threshold
    return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double c = std::cos(theta), s = std::sin(theta), c1 = 1.0 - c;
  const double x = r[0] / theta, y = r[1] / theta, z = r[2] / theta;
  return {c + c1 * x * x,     c1 * x * y - s * z, c1 * x * z + s * y,
          c1 * x * y + s * z, c + c1 * y * y,     c1 * y * z - s * x,
          c1 * x * z - s * y, c1 * y * z + s * x, c + c1 * z * z};
}

std::array<double, 3> vector_from_rotation(const std::array<double, 9>& m) {
  const Eigen::Matrix3d given =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(given, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  double rx = R(2, 1) - R(1, 2), ry = R(0, 2) - R(2, 0), rz = R(1, 0) - R(0, 1);
  const double s = std::sqrt((rx * rx + ry * ry + rz * rz) * 0.25);
  const double c = std::clamp((R(0, 0) + R(1, 1) + R(2, 2) - 1.0) * 0.5, -1.0, 1.0);
  const double theta = std::acos(c);
  if (s < 1e-5) {
    if (c > 0)
      return {0.0, 0.0, 0.0};
    // Near pi: the axis from the diagonal, its signs from the off-diagonal terms (as OpenCV).
    double t = (R(0, 0) + 1) * 0.5;
    rx = std::sqrt(std::max(t, 0.0));
    t = (R(1, 1) + 1) * 0.5;
    ry = std::sqrt(std::max(t, 0.0)) * (R(0, 1) < 0 ? -1.0 : 1.0);
    t = (R(2, 2) + 1) * 0.5;
    rz = std::sqrt(std::max(t, 0.0)) * (R(0, 2) < 0 ? -1.0 : 1.0);
    if (std::fabs(rx) < std::fabs(ry) && std::fabs(rx) < std::fabs(rz) &&
        (R(1, 2) > 0) != (ry * rz > 0))
      rz = -rz;
    const double n = std::sqrt(rx * rx + ry * ry + rz * rz);
    return {rx * theta / n, ry * theta / n, rz * theta / n};
  }
  const double vth = theta / (2 * s);
  return {rx * vth, ry * vth, rz * vth};
}

bool parse_stereo_calibration(std::string_view text, const std::string& source_name,
                              StereoCalibration& out, CalibrationError& error) {
  Parser parser(text, source_name);
  std::vector<Entry> entries;
  if (!parser.parse(entries)) {
    error = parser.error();
    return false;
  }
  auto fail = [&](int line, std::string reason) {
    error = CalibrationError{source_name, line, std::move(reason)};
    return false;
  };
  StereoCalibration c;
  for (const char* key : {"image_width", "image_height"}) {
    const Entry* e = find(entries, key);
    if (e == nullptr)
      return fail(parser.last_line(), std::string("missing key '") + key + "'");
    int value = 0;
    const std::string& s = e->scalar;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (e->is_matrix || ec != std::errc() || end != s.data() + s.size() || value < 1 ||
        value > kMaxImageSide)
      return fail(e->line, std::string(key) + " must be an integer 1.." +
                               std::to_string(kMaxImageSide) + " (got " + rcs::quoted(s) + ")");
    (key[6] == 'w' ? c.width : c.height) = value;
  }
  auto matrix = [&](const char* key, const Matrix*& m) {
    const Entry* e = find(entries, key);
    if (e == nullptr)
      return fail(parser.last_line(), std::string("missing key '") + key + "'");
    if (!e->is_matrix)
      return fail(e->line, std::string(key) + " must be an !!opencv-matrix");
    m = &e->matrix;
    return true;
  };
  for (int k = 0; k < 2; ++k) {
    const char* m_key = k == 0 ? "M1" : "M2";
    const char* d_key = k == 0 ? "D1" : "D2";
    const Matrix* m = nullptr;
    const Matrix* d = nullptr;
    if (!matrix(m_key, m) || !matrix(d_key, d))
      return false;
    if (m->rows != 3 || m->cols != 3)
      return fail(m->line, std::string("matrix ") + m_key + " must be 3x3 (got " +
                               std::to_string(m->rows) + "x" + std::to_string(m->cols) + ")");
    const std::vector<double>& a = m->data;
    if (!(a[0] > 0.0) || !(a[4] > 0.0) || a[3] != 0.0 || a[6] != 0.0 || a[7] != 0.0 || a[8] != 1.0)
      return fail(m->line, std::string("matrix ") + m_key +
                               " is no camera matrix (fx > 0, fy > 0, second row 0 fy cy, third "
                               "row 0 0 1)");
    CameraIntrinsics& cam = c.camera[static_cast<std::size_t>(k)];
    std::copy(a.begin(), a.end(), cam.matrix.begin());
    const int n = d->rows * d->cols;
    if ((d->rows != 1 && d->cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
      return fail(d->line, std::string("matrix ") + d_key +
                               " must be a vector of 4, 5, 8, 12 or 14 coefficients (got " +
                               std::to_string(d->rows) + "x" + std::to_string(d->cols) + ")");
    std::copy(d->data.begin(), d->data.end(), cam.distortion.begin());
    cam.distortion_count = n;
    if (n == 14 && (cam.distortion[12] != 0.0 || cam.distortion[13] != 0.0))
      return fail(d->line, std::string("matrix ") + d_key +
                               ": a tilted sensor (tau_x, tau_y not 0) is not supported");
  }
  const Matrix* r = nullptr;
  const Matrix* t = nullptr;
  if (!matrix("R", r) || !matrix("T", t))
    return false;
  if (r->rows * r->cols == 3 && (r->rows == 1 || r->cols == 1)) {
    c.rotation = rotation_from_vector({r->data[0], r->data[1], r->data[2]});
  } else if (r->rows == 3 && r->cols == 3) {
    std::copy(r->data.begin(), r->data.end(), c.rotation.begin());
  } else {
    return fail(r->line, "matrix R must be 3x3 or a 3-element rotation vector (got " +
                             std::to_string(r->rows) + "x" + std::to_string(r->cols) + ")");
  }
  // A rotation: orthonormal with determinant +1. stereoCalibrate's R is so to about 1e-15; the
  // tolerance only catches a damaged or hand-edited file.
  const Eigen::Matrix3d rot =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.rotation.data());
  // allFinite first: a rotation vector too long for a double gives NaN, and NaN passes the rest.
  if (!rot.allFinite() ||
      (rot * rot.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rot.determinant() < 0.0)
    return fail(r->line, "matrix R is not a rotation (R R^T = I and det R = 1, within 1e-6)");
  if (t->rows * t->cols != 3 || (t->rows != 1 && t->cols != 1))
    return fail(t->line, "matrix T must be 3x1 (got " + std::to_string(t->rows) + "x" +
                             std::to_string(t->cols) + ")");
  std::copy(t->data.begin(), t->data.end(), c.translation.begin());
  if (!(std::hypot(c.translation[0], c.translation[1], c.translation[2]) > 0.0))
    return fail(t->line, "matrix T is zero: the cameras must be apart");
  out = c;
  return true;
}

bool load_stereo_calibration(const std::string& path, StereoCalibration& out,
                             CalibrationError& error) {
  std::string text;
  rcs::ConfigError read_error;
  if (!rcs::read_small_file(path, kMaxCalibrationFileBytes, "a calibration file", text,
                            read_error)) {
    error = CalibrationError{path, 0, read_error.reason};
    return false;
  }
  return parse_stereo_calibration(text, path, out, error);
}

}  // namespace traverse::perception::rectify
