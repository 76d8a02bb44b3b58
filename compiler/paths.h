// Target paths in world space, computed from the body. Each planner returns
// waypoints for a track's centre (the track starts where its nodes are and
// passes through these); they keep a clearance from the body surface.
#pragma once
#include <vector>

#include "compiler/body_info.h"

namespace drape::compiler::paths {

// From `from` to `to` in a straight line, pushed out of the body wherever the
// line would pass closer than `clearance` to it (so a pin carried from the
// back to the chest goes over the shoulder, not through it).
std::vector<Vec3> straight(const BodyInfo& body, const Vec3& from, const Vec3& to, double clearance);

// Along a limb chain from its tip (hand) to its root (shoulder), above the
// limb at `clearance` from its surface: each joint raised by its radius plus
// the clearance along `side` (usually up).
std::vector<Vec3> along_chain(const Landmark& chain, double clearance, const Vec3& side);

// Round a ring landmark, `turns` times, starting at the angle of `from` and
// going anticlockwise seen from above when `anticlockwise` (the wearer's
// front to left to back). Each turn lies `layer_step` further out than the
// last so layers do not collide. Sampled every ~15 degrees.
std::vector<Vec3> wrap(const Landmark& ring, const Vec3& from, double turns, bool anticlockwise, double clearance,
                       double layer_step);

// The winding (in turns, signed, anticlockwise from above positive) of a
// polyline round a vertical axis through `center`.
double winding_turns(const std::vector<Vec3>& points, const Vec3& center);

// Down the front, between the legs under the crotch, and up the back to `to`.
std::vector<Vec3> between_legs(const BodyInfo& body, const Vec3& from, const Vec3& crotch, const Vec3& to,
                               double clearance);

struct ThrowPath {
  std::vector<Vec3> points;
  // Fraction of the path's length at which it has passed over the landmark.
  double pass_fraction = 0.5;
};

// An arc from `from` up and over `over` (a landmark with outward normal) at
// `clearance` above it, and down the far side.
ThrowPath throw_over(const BodyInfo& body, const Vec3& from, const Landmark& over, double clearance);

// Each point taken to the ring at its own bearing round the ring's centre,
// `out` beyond the ring (an ellipse of the ring's semi-axes): a hem lifted
// to the waist all round. Points that wind round more than once (in their
// order) keep their layers' order, inner to outer as they are now, each
// layer `layer_gap` further out, so no two layers are brought to one place.
// `folded_up`: the points are a hem brought up outside the cloth above it,
// which turns the stack over: the layer now innermost ends outermost (fold
// a stack of two layers up over itself and the inner one goes round the
// outside of the bend). `max_length` > 0: the points (an edge of the cloth,
// in order) are drawn together round their middle bearing until the path
// through them is no longer than that (an edge as long as the waist is
// round cannot lie round the outside of the cloth there at full length).
// `around`: cloth already round the ring there (points near its height):
// at each bearing the points go `out` beyond that cloth where it stands
// further out than the ring (a wrap laid round the hips stands off the
// waist), so a hem lifted to the waist comes up over the wrap, not into it.
// `ranks`, if given, gets each point's layer: 0 innermost at the ring.
std::vector<Vec3> onto_ring(const Landmark& ring, const std::vector<Vec3>& points, double out, double layer_gap,
                            bool folded_up = false, double max_length = 0.0,
                            const std::vector<Vec3>& around = {}, std::vector<int>* ranks = nullptr);

// For each point of an edge wound round a ring's centre (in order), how
// much it lies under another turn of the same edge: 1 where a point of
// another turn is at its bearing (within 15 degrees) and further out, 0
// where none is and the nearest such point along the edge is `ramp` or
// more away, in between linearly. A wound hem folded up must bring these
// up after the turn over them (under its fold), or pass through it.
std::vector<double> under_another_turn(const Landmark& ring, const std::vector<Vec3>& points, double ramp);

// Length of a polyline.
double length(const std::vector<Vec3>& points);

}  // namespace drape::compiler::paths
