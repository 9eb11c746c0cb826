#include "tmtrack/camera/angles.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {

void SensorSpec::validate() const {
  require(std::isfinite(sensor_width_mm) && sensor_width_mm > 0.0, "camera.sensor_width_mm", sensor_width_mm, "> 0");
  require(std::isfinite(sensor_height_mm) && sensor_height_mm > 0.0, "camera.sensor_height_mm", sensor_height_mm,
          "> 0");
  require(std::isfinite(focal_mm) && focal_mm > 0.0, "camera.focal_mm", focal_mm, "> 0");
  require(width >= 1, "camera.width", width, ">= 1");
  require(height >= 1, "camera.height", height, ">= 1");
  require(std::isnan(u0) || std::isfinite(u0), "camera.u0", u0, "finite or NaN (image centre)");
  require(std::isnan(v0) || std::isfinite(v0), "camera.v0", v0, "finite or NaN (image centre)");
}

BearingCamera BearingCamera::from_sensor(const SensorSpec& spec) {
  spec.validate();
  BearingCamera c;
  c.fx_ = spec.focal_mm / (spec.sensor_width_mm / spec.width);
  c.fy_ = spec.focal_mm / (spec.sensor_height_mm / spec.height);
  c.u0_ = std::isnan(spec.u0) ? spec.width / 2.0 : spec.u0;
  c.v0_ = std::isnan(spec.v0) ? spec.height / 2.0 : spec.v0;
  c.size_ = {spec.width, spec.height};
  return c;
}

BearingCamera BearingCamera::from_calibration(const cv::Mat& camera_matrix, const cv::Mat& distortion,
                                              cv::Size size) {
  if (camera_matrix.rows != 3 || camera_matrix.cols != 3) {
    throw Error("camera_matrix must be 3x3, got " + std::to_string(camera_matrix.rows) + "x" +
                std::to_string(camera_matrix.cols));
  }
  cv::Mat k;
  camera_matrix.convertTo(k, CV_64F);
  BearingCamera c;
  c.fx_ = k.at<double>(0, 0);
  c.fy_ = k.at<double>(1, 1);
  require(std::isfinite(c.fx_) && c.fx_ > 0.0, "camera_matrix[0][0] (fx)", c.fx_, "> 0");
  require(std::isfinite(c.fy_) && c.fy_ > 0.0, "camera_matrix[1][1] (fy)", c.fy_, "> 0");
  require(std::abs(k.at<double>(0, 1)) < 1e-12, "camera_matrix[0][1] (skew)", k.at<double>(0, 1), "0");
  c.u0_ = k.at<double>(0, 2) + 0.5;  // OpenCV's pixel centres are at integers; tmtrack's at +0.5
  c.v0_ = k.at<double>(1, 2) + 0.5;
  require(std::isfinite(c.u0_), "camera_matrix[0][2] (cx)", c.u0_, "finite");
  require(std::isfinite(c.v0_), "camera_matrix[1][2] (cy)", c.v0_, "finite");
  require(size.width >= 1, "image_width", size.width, ">= 1");
  require(size.height >= 1, "image_height", size.height, ">= 1");
  c.size_ = size;
  if (!distortion.empty()) {
    cv::Mat d;
    distortion.reshape(1, 1).convertTo(d, CV_64F);
    const int n = d.cols;
    require(n == 4 || n == 5 || n == 8 || n == 12 || n == 14, "distortion_coefficients (count)", n,
            "4, 5, 8, 12 or 14");
    if (cv::countNonZero(d) > 0) c.distortion_ = d;
  }
  return c;
}

namespace {

double read_number(const cv::FileNode& node, const std::filesystem::path& path, const char* key) {
  if (node.empty() || (!node.isReal() && !node.isInt())) {
    throw Error(path.string() + ": key '" + key + "' is missing or not a number");
  }
  return static_cast<double>(node);
}

}  // namespace

BearingCamera BearingCamera::load(const std::filesystem::path& path) {
  // cv::FileStorage reads YAML only after a `%YAML:1.0` first line; plain YAML (as `--config` takes) gets one.
  std::string text = read_text_file(path);
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  const char lead = first == std::string::npos ? '\0' : text[first];
  int format = cv::FileStorage::FORMAT_YAML;
  if (lead == '<') {
    format = cv::FileStorage::FORMAT_XML;
  } else if (lead == '{') {
    format = cv::FileStorage::FORMAT_JSON;
  } else if (text.compare(first == std::string::npos ? 0 : first, 6, "%YAML:") != 0) {
    if (lead == '%') text.erase(0, text.find('\n'));  // another directive (`%YAML 1.2`): replaced
    text = "%YAML:1.0\n" + text;
  }
  cv::FileStorage fs;
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | format)) {
      throw Error(path.string() + ": cannot read the camera file");
    }
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": not a camera file: expected YAML `key: value` lines (sensor_width_mm, "
                "sensor_height_mm, focal_mm, width, height) or an OpenCV calibration in YAML, XML or JSON (" +
                e.err + ")");
  }
  const cv::FileNode root = fs.root();
  if (!root["camera_matrix"].empty()) {
    cv::Mat k, d;
    root["camera_matrix"] >> k;
    if (!root["distortion_coefficients"].empty()) root["distortion_coefficients"] >> d;
    if (k.empty()) throw Error(path.string() + ": camera_matrix is not an OpenCV matrix (!!opencv-matrix)");
    cv::Mat k64;
    k.convertTo(k64, CV_64F);
    const int w = root["image_width"].empty()
                      ? static_cast<int>(std::lround(2.0 * k64.at<double>(0, 2) + 1.0))
                      : static_cast<int>(read_number(root["image_width"], path, "image_width"));
    const int h = root["image_height"].empty()
                      ? static_cast<int>(std::lround(2.0 * k64.at<double>(1, 2) + 1.0))
                      : static_cast<int>(read_number(root["image_height"], path, "image_height"));
    try {
      return from_calibration(k64, d, {w, h});
    } catch (const Error& e) {
      throw Error(path.string() + ": " + e.what());
    }
  }
  SensorSpec spec;
  spec.sensor_width_mm = read_number(root["sensor_width_mm"], path, "sensor_width_mm");
  spec.sensor_height_mm = read_number(root["sensor_height_mm"], path, "sensor_height_mm");
  spec.focal_mm = read_number(root["focal_mm"], path, "focal_mm");
  spec.width = static_cast<int>(read_number(root["width"], path, "width"));
  spec.height = static_cast<int>(read_number(root["height"], path, "height"));
  if (!root["u0"].empty()) spec.u0 = read_number(root["u0"], path, "u0");
  if (!root["v0"].empty()) spec.v0 = read_number(root["v0"], path, "v0");
  try {
    return from_sensor(spec);
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
}

void BearingCamera::save_calibration(const std::filesystem::path& path) const {
  const cv::Mat k = (cv::Mat_<double>(3, 3) << fx_, 0.0, u0_ - 0.5, 0.0, fy_, v0_ - 0.5, 0.0, 0.0, 1.0);
  cv::FileStorage fs;
  try {
    if (!fs.open(path.string(), cv::FileStorage::WRITE)) throw Error(path.string() + ": cannot write camera file");
    fs << "image_width" << size_.width << "image_height" << size_.height << "camera_matrix" << k
       << "distortion_coefficients" << (distortion_.empty() ? cv::Mat::zeros(1, 5, CV_64F) : distortion_);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot write camera file (" + e.err + ")");
  }
}

Bearing BearingCamera::bearing(const Point& pixel) const {
  if (!is_finite(pixel)) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  double xn = (pixel.x - u0_) / fx_;
  double yn = (pixel.y - v0_) / fy_;
  if (!distortion_.empty()) {
    const cv::Mat k = (cv::Mat_<double>(3, 3) << fx_, 0.0, u0_ - 0.5, 0.0, fy_, v0_ - 0.5, 0.0, 0.0, 1.0);
    std::vector<cv::Point2d> in{{pixel.x - 0.5, pixel.y - 0.5}}, out;
    cv::undistortPoints(in, out, k, distortion_, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    xn = out[0].x;
    yn = out[0].y;
  }
  return {std::atan(xn), std::atan(yn)};
}

Point BearingCamera::pixel(const Bearing& b) const {
  const double xn = std::tan(b.alpha);
  const double yn = std::tan(b.beta);
  if (distortion_.empty()) return {u0_ + fx_ * xn, v0_ + fy_ * yn};
  const cv::Mat k = (cv::Mat_<double>(3, 3) << fx_, 0.0, u0_ - 0.5, 0.0, fy_, v0_ - 0.5, 0.0, 0.0, 1.0);
  std::vector<cv::Point3d> in{{xn, yn, 1.0}};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, distortion_, out);
  return {out[0].x + 0.5, out[0].y + 0.5};
}

double BearingCamera::half_fov_x() const { return std::atan(std::min(u0_, size_.width - u0_) / fx_); }
double BearingCamera::half_fov_y() const { return std::atan(std::min(v0_, size_.height - v0_) / fy_); }

}  // namespace tmtrack
