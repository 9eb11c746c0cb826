#include "tmtrack/match/similarity.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

bool supported(const cv::Mat& m) {
  return m.channels() == 1 && (m.depth() == CV_8U || m.depth() == CV_32F || m.depth() == CV_64F);
}

/// Both patches as CV_64F, after checking the contract.
void as_double(const cv::Mat& a, const cv::Mat& b, const char* what, cv::Mat& da, cv::Mat& db) {
  if (a.empty() || b.empty()) throw Error(std::string(what) + ": a patch is empty");
  if (!supported(a) || !supported(b)) {
    throw Error(std::string(what) + ": patches must be single-channel CV_8U, CV_32F or CV_64F");
  }
  if (a.size() != b.size()) {
    throw Error(std::string(what) + ": patch sizes differ (" + std::to_string(a.cols) + "x" +
                std::to_string(a.rows) + " vs " + std::to_string(b.cols) + "x" + std::to_string(b.rows) + ")");
  }
  a.convertTo(da, CV_64F);
  b.convertTo(db, CV_64F);
}

template <class F>
void for_each_pair(const cv::Mat& da, const cv::Mat& db, F&& f) {
  for (int y = 0; y < da.rows; ++y) {
    const double* pa = da.ptr<double>(y);
    const double* pb = db.ptr<double>(y);
    for (int x = 0; x < da.cols; ++x) f(pa[x], pb[x]);
  }
}

double mean_of(const cv::Mat& d) { return cv::mean(d)[0]; }

}  // namespace

double sad(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat da, db;
  as_double(a, b, "sad", da, db);
  double sum = 0.0;
  for_each_pair(da, db, [&](double x, double y) { sum += std::abs(x - y); });
  return sum;
}

double ssd(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat da, db;
  as_double(a, b, "ssd", da, db);
  double sum = 0.0;
  for_each_pair(da, db, [&](double x, double y) { sum += (x - y) * (x - y); });
  return sum;
}

double zncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat da, db;
  as_double(a, b, "zncc", da, db);
  const double ma = mean_of(da);
  const double mb = mean_of(db);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for_each_pair(da, db, [&](double x, double y) {
    sab += (x - ma) * (y - mb);
    saa += (x - ma) * (x - ma);
    sbb += (y - mb) * (y - mb);
  });
  const double denominator = std::sqrt(saa * sbb);
  if (!(denominator > 0.0)) return 0.0;
  return std::clamp(sab / denominator, -1.0, 1.0);
}

double nsad(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat da, db;
  as_double(a, b, "nsad", da, db);
  const double ma = mean_of(da);
  const double mb = mean_of(db);
  double sum = 0.0;
  for_each_pair(da, db, [&](double x, double y) {
    sum += std::abs((x - ma) - (y - mb)) / std::max({x, y, kNsadMinDenominator});
  });
  return sum;
}

}  // namespace tmtrack
