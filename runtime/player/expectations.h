// Checks an `expect` statement against the final drape.
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "compiler/schedule.h"
#include "runtime/player/player.h"
#include "runtime/solver/collider.h"

namespace drape::runtime {

// How near cloth must come to a landmark to cover it (and stay away to leave it bare).
inline constexpr double kCoverRadius = 0.06;
// How far out from a landmark, along its normal, cloth hanging over it still covers it.
inline constexpr double kCoverReach = 0.25;

// covers: some cloth vertex within kCoverRadius of the landmark's surface
//         point, or a cloth triangle within kCoverReach straight out from it
//         along its normal (a skirt hanging over a knee).
// bare:   neither.
// wraps:  rays from the ring's centre outwards, every 10 degrees in the ring's
//         plane, each cross the cloth at least N times.
// above / below: every subject node (or the whole garment) is above / below
//         the landmark's height (1 cm tolerance).
ExpectationResult evaluate_expectation(const sched::Expectation& e, const std::vector<Eigen::Vector3d>& positions,
                                       const std::vector<std::array<int, 3>>& triangles, const Collider& body);

// The fewest layers of cloth round a ring: a ray out from the ring's centre
// every `step_deg` in its plane counts the cloth it crosses, at heights from
// the ring's down to `kWrapsBand` under it (the waistband), and each bearing
// counts the most it found at any of those heights. `fewest_at_deg`, if
// given, gets the bearing with the fewest (0° the body's front, 90° the
// wearer's left, 180° the back).
constexpr double kWrapsBand = 0.04;
constexpr int kWrapsHeights = 5;
int min_layers_around(const sched::Expectation& e, const std::vector<Eigen::Vector3d>& positions,
                      const std::vector<std::array<int, 3>>& triangles, double step_deg = 10,
                      double* fewest_at_deg = nullptr);

// Where a bearing round the body points, in words: "front", "front left",
// "left", … (the wearer's left and right; 0° the front, 90° the left).
std::string bearing_words(double deg);

}  // namespace drape::runtime
