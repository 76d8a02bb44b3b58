// Plane-curve measurements of one stroke: resampling, smoothing, and the
// Indian paper's test of whether a stroke is closer to a straight line or to
// a higher-order curve (Section 3.1, first bottom stroke).
#pragma once
#include <vector>

#include <Eigen/Core>

namespace drape::sketch {

using Polyline = std::vector<Eigen::Vector2d>;

double arc_length(const Polyline& points);

// `n` (>= 2) points evenly spaced by arc length, from the first point to the
// last. Requires arc_length(points) > 0.
Polyline resample(const Polyline& points, int n);

// A moving average over 2·half + 1 points, the window shrinking symmetrically
// near the ends so that the end points stay where they are.
Polyline smooth(const Polyline& points, int half);

// How a stroke departs from a straight line. The stroke is resampled evenly
// by arc length and put in the frame of its chord (u along, v across); v(u)
// is fitted by least squares once with a straight line and once with a
// cubic. Noise costs both fits alike; a bend costs only the line. So
//   bend = (rms_line − rms_cubic) / length
// is ~0 for a straight stroke however shaky, and ≈ 0.3 · sag / length for a
// shallow arc whose middle stands `sag` off its chord.
struct BendFit {
  double length = 0;     // arc length, m
  double rms_line = 0;   // m
  double rms_cubic = 0;  // m
  double bend = 0;       // dimensionless, see above
};
BendFit fit_bend(const Polyline& points);

// The perimeter of an ellipse with semi-axes a and b (Ramanujan's second
// approximation; exact for a circle, within 0.0004 % for a/b up to 3).
double ellipse_perimeter(double a, double b);

}  // namespace drape::sketch
