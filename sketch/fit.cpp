#include "sketch/fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace drape::sketch {

double arc_length(const Polyline& points) {
  double l = 0;
  for (size_t i = 1; i < points.size(); ++i) l += (points[i] - points[i - 1]).norm();
  return l;
}

Polyline resample(const Polyline& points, int n) {
  n = std::max(n, 2);
  const double total = arc_length(points);
  Polyline out;
  out.reserve(static_cast<size_t>(n));
  size_t seg = 1;
  double seg_start = 0;  // arc length at points[seg - 1]
  for (int k = 0; k < n; ++k) {
    const double s = total * k / (n - 1);
    while (seg + 1 < points.size() && seg_start + (points[seg] - points[seg - 1]).norm() < s) {
      seg_start += (points[seg] - points[seg - 1]).norm();
      ++seg;
    }
    const double len = (points[seg] - points[seg - 1]).norm();
    const double u = len > 0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
    out.push_back(points[seg - 1] + u * (points[seg] - points[seg - 1]));
  }
  out.back() = points.back();
  return out;
}

Polyline smooth(const Polyline& points, int half) {
  const int n = static_cast<int>(points.size());
  Polyline out(points.size());
  for (int i = 0; i < n; ++i) {
    const int h = std::min({half, i, n - 1 - i});
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int j = i - h; j <= i + h; ++j) sum += points[static_cast<size_t>(j)];
    out[static_cast<size_t>(i)] = sum / (2 * h + 1);
  }
  return out;
}

namespace {

// RMS of the residuals of the least-squares polynomial v(u) of `degree`.
double polynomial_rms(const Eigen::VectorXd& u, const Eigen::VectorXd& v, int degree) {
  Eigen::MatrixXd a(u.size(), degree + 1);
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    double p = 1;
    for (int d = 0; d <= degree; ++d) {
      a(i, d) = p;
      p *= u(i);
    }
  }
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(v);
  return std::sqrt((a * coef - v).squaredNorm() / static_cast<double>(u.size()));
}

}  // namespace

BendFit fit_bend(const Polyline& points) {
  BendFit f;
  f.length = arc_length(points);
  if (f.length <= 0 || points.size() < 2) return f;
  // Evenly spaced, so every stretch of the stroke weighs alike however it was sampled.
  const Polyline even = resample(points, 64);
  // The frame of the chord: u along it, v across. A hem is a graph over its
  // chord, however deep its curve; a stroke that closes on itself has no
  // chord, and its principal axis serves.
  Eigen::Vector2d axis = even.back() - even.front();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : even) mean += p;
  mean /= static_cast<double>(even.size());
  if (axis.norm() < 0.2 * f.length) {
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : even) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    axis = eig.eigenvectors().col(1);
  }
  axis.normalize();
  const Eigen::Vector2d across(-axis.y(), axis.x());
  Eigen::VectorXd u(static_cast<Eigen::Index>(even.size())), v(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    // Scaled to about [-1, 1] so the cubic's columns are well conditioned.
    u(i) = (even[static_cast<size_t>(i)] - mean).dot(axis) / f.length * 2;
    v(i) = (even[static_cast<size_t>(i)] - mean).dot(across);
  }
  f.rms_line = polynomial_rms(u, v, 1);
  f.rms_cubic = polynomial_rms(u, v, 3);
  f.bend = std::max(0.0, f.rms_line - f.rms_cubic) / f.length;
  return f;
}

double ellipse_perimeter(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return M_PI * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

}  // namespace drape::sketch
