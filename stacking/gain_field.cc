#include "stacking/gain_field.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace ento3d {
namespace {

cv::Vec6d Basis(double u, double v) {
  return cv::Vec6d(1, u, v, u * u, u * v, v * v);
}

double Median(std::vector<double> values) {
  if (values.empty()) return 1.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2,
                   values.end());
  return values[values.size() / 2];
}

}  // namespace

cv::Vec3d GainField::CentreGain() const {
  return cv::Vec3d(coefficients[0][0], coefficients[1][0], coefficients[2][0]);
}

bool GainField::IsIdentity() const {
  for (const cv::Vec6d& c : coefficients) {
    if (c != cv::Vec6d(1, 0, 0, 0, 0, 0)) return false;
  }
  return true;
}

void GainField::Apply(cv::Mat* image) const {
  Require(image->type() == CV_32FC3, "GainField::Apply: needs CV_32FC3");
  if (IsIdentity()) return;
  const double w = image->cols, h = image->rows;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < image->rows; ++y) {
    float* p = image->ptr<float>(y);
    const double v = (y - 0.5 * h) / w;
    // Along a row the field is a quadratic in u: a + b u + c u^2.
    double a[3], b[3], c[3];
    for (int ch = 0; ch < 3; ++ch) {
      const cv::Vec6d& k = coefficients[ch];
      a[ch] = k[0] + k[2] * v + k[5] * v * v;
      b[ch] = k[1] + k[4] * v;
      c[ch] = k[3];
    }
    for (int x = 0; x < image->cols; ++x) {
      const double u = (x - 0.5 * w) / w;
      for (int ch = 0; ch < 3; ++ch) {
        p[3 * x + ch] *= static_cast<float>(a[ch] + u * (b[ch] + u * c[ch]));
      }
    }
  }
}

GainField EstimateGainField(const cv::Mat& reference, const cv::Mat& slice,
                            const cv::Mat& valid, cv::Size full_size,
                            GainModel model) {
  GainField field;
  if (model == GainModel::kNone) return field;
  Require(reference.type() == CV_32FC3 && slice.type() == CV_32FC3 &&
              reference.size() == slice.size(),
          "EstimateGainField: needs two CV_32FC3 images of one size");
  const double scale = static_cast<double>(reference.cols) / full_size.width;
  const double w = full_size.width, h = full_size.height;
  for (int c = 0; c < 3; ++c) {
    std::vector<cv::Vec6d> basis;
    std::vector<double> ratio;
    for (int y = 0; y < reference.rows; ++y) {
      const float* r = reference.ptr<float>(y);
      const float* s = slice.ptr<float>(y);
      const uchar* m = valid.empty() ? nullptr : valid.ptr<uchar>(y);
      const double v = ((y + 0.5) / scale - 0.5 - 0.5 * h) / w;
      for (int x = 0; x < reference.cols; ++x) {
        if ((m && !m[x]) || r[3 * x + c] < 8 || s[3 * x + c] < 8) continue;
        basis.push_back(Basis(((x + 0.5) / scale - 0.5 - 0.5 * w) / w, v));
        ratio.push_back(r[3 * x + c] / s[3 * x + c]);
      }
    }
    if (ratio.size() < 12) continue;  // too little to fit: leave gain 1
    const double median = Median(ratio);
    field.coefficients[c] = cv::Vec6d(median, 0, 0, 0, 0, 0);
    if (model == GainModel::kGlobal) continue;
    // Iteratively reweighted least squares, rejecting specimen pixels whose
    // ratio differs from the fit (defocus, parallax) by more than 3 sigma.
    std::vector<double> residual(ratio.size());
    double sigma = 0;
    for (int iteration = 0; iteration < 4; ++iteration) {
      for (size_t i = 0; i < ratio.size(); ++i) {
        residual[i] = std::abs(ratio[i] - field.coefficients[c].dot(basis[i]));
      }
      sigma = std::max(1e-4, 1.4826 * Median(residual));
      cv::Matx66d normal = cv::Matx66d::zeros();
      cv::Vec6d rhs(0, 0, 0, 0, 0, 0);
      for (size_t i = 0; i < ratio.size(); ++i) {
        if (residual[i] > 3 * sigma) continue;
        normal += basis[i] * basis[i].t();
        rhs += basis[i] * ratio[i];
      }
      cv::Vec6d solution;
      if (!cv::solve(normal, rhs, solution, cv::DECOMP_SVD)) break;
      field.coefficients[c] = solution;
    }
  }
  return field;
}

}  // namespace ento3d
