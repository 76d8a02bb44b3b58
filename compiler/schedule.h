// The schedule: the compiler's output and the runtime's input. A plain,
// timed list of constraint tracks on cloth nodes, with the garments' setup
// and the expectations to check at the end. It has a canonical text form
// (stable order, fixed number formats; `drape compile --emit schedule`) and
// a JSON form that the runtime can load back.
#pragma once
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "compiler/body_info.h"
#include "compiler/geometry.h"
#include "compiler/pattern_info.h"

namespace drape::sched {

inline constexpr double kForever = std::numeric_limits<double>::infinity();

// Where a track came from: the statement's file, line and column, and its
// verb phrase (first words), for progress lines and runtime reports.
struct SourceRef {
  std::string file;
  int line = 0;
  int column = 0;
  std::string text;
};

// Measured fabric, SI units. Stretch and shear are membrane stiffnesses
// (N/m); bending is the flexural rigidity per unit width (N·m).
struct Material {
  std::string name = "default";
  double density = 0.2;          // areal density, kg/m²
  double stretch_warp = 2.0e4;   // N/m, along u
  double stretch_weft = 2.0e4;   // N/m, along v
  double shear = 1.0e3;          // N/m
  double bending = 1.0e-5;       // N·m
  double strain_limit = 0.05;    // max edge strain the solver allows
  double friction = 0.4;         // Coulomb, cloth on body and cloth on cloth
  double damping = 0.02;         // fraction of velocity lost per second to air
  double thickness = 0.002;      // collision thickness, m
};

// An sRGB colour, components in [0, 1].
struct Color {
  double r = 0.9, g = 0.9, b = 0.9;
};

// A colour region of the pattern: nodes with `v` in [v_min, v_max] (pattern
// metres), or u in [u_min, u_max] ; the praetexta's purple band, a sari's border.
struct Band {
  std::string name;
  double u_min = -1e9, u_max = 1e9, v_min = -1e9, v_max = 1e9;
  Color color;
};

struct Garment {
  std::string name;
  PatternSpec pattern;
  Material material;
  Color color;
  std::vector<Band> bands;
  // World position of every pattern node at t = 0 (the placement).
  std::vector<Vec3> initial_positions;
  std::string placement;  // how it was placed, in words ("flat above the body", "around waist")
};

// What a track does with its nodes.
//  - Drive: the nodes' centre follows `waypoints` from `start` to `end`
//    (eased so it starts and ends at rest), then holds at the last one
//    until `release`. Each node keeps its offset from the centre as it was
//    at `start` when `keep_shape`, else every node goes to the centre.
//  - Tuck: as Drive, but the end point lies just under the outer layer at
//    the body; the runtime attaches the nodes to the body there.
enum class TrackKind { Drive, Tuck };

// A band round a ring fitted to the body below it: at `depth` of cloth
// below the top edge, the band's ellipse is `scale` times the straight
// tube's (1: the tube, wide enough for every ring it hangs past, the hips;
// less where the body is narrower, at the waist, where the cloth is
// gathered in), and that row is `fall` below the top edge (less than its
// depth where the cloth slopes in). Between samples it is interpolated;
// below the last the band hangs straight down.
struct BandRow {
  double depth = 0;
  double scale = 1;
  double fall = 0;
};
// The row at `depth` of a fitted band (empty `fit`: the straight tube).
BandRow band_row_at(const std::vector<BandRow>& fit, double depth);

// A wrap laid on round a ring the way a dresser does it: the cloth beyond
// the band is laid on layer by layer, each row at its own height, on an
// elliptic spiral that continues the band's ellipse (the same centre and
// axes, `gap` further out per turn), while the part not yet laid is carried
// flat, straight on from where the laying has reached. The runtime plays
// it from these numbers (`LayPath`); nothing here is sampled.
struct Lay {
  Vec3 centre = Vec3::Zero();  // the ellipse's centre, at the top edge's height
  double rx = 0, rz = 0;       // its half-axes, across and front to back
  // Angle from the back (-z) where the band ends and the laying starts
  // (position = centre - ((rx + g) sin θ, drop, (rz + g) cos θ)), and which
  // way it goes on (+1: θ grows).
  double start_angle = 0;
  double direction = 1;
  double opening = 0;  // angle (rad) of the band's opening: the first lap climbs one `gap` over it
  double gap = 0.01;   // m added to the radius per turn, so layers never meet
  double length = 0;   // m of cloth laid by the end of the track
  // How far the ellipse's centre moves across and front to back (x, z) for
  // each metre below the top edge: a band hung round legs that stand
  // behind the waist leans back with them (zero on most bodies).
  Vec3 lean = Vec3::Zero();
  // The band's fit to the body: each row lies on the ellipse scaled by its
  // row's `scale` (the layers still `gap` apart), `fall` below the top
  // edge; the part carried flat leaves from there. Empty: a straight tube.
  std::vector<BandRow> fit;
  // Per node (same order as the track's nodes): cloth distance from the
  // band's end along the rows, and depth below the top edge.
  std::vector<double> distance;
  std::vector<double> drop;
};

struct Track {
  int id = 0;                // position in the sorted schedule, from 1
  std::string garment;
  std::vector<int> nodes;    // sorted pattern node indices
  TrackKind kind = TrackKind::Drive;
  double start = 0;          // s
  double end = 0;            // s; the drive ends here
  double release = kForever; // s; hold until here, then let go (kForever: held to the end)
  double release_fade = 0.25;  // s over which the hold fades out at `release`
  bool from_current = true;  // the path starts where the nodes' centre is at `start`
  bool keep_shape = true;
  // The centre's path in world space. With `from_current`, the runtime puts
  // the centre's position at `start` in front of these.
  std::vector<Vec3> waypoints;
  // Optional per-node final offsets (same length as `nodes`) that replace the
  // captured ones: used by fold and pleat, whose nodes change shape.
  std::vector<Vec3> target_offsets;
  // A bunch drawn along its path, as a hand pulls an end through between the
  // legs: per node (same order as `nodes`), how far behind the path's
  // leading point it follows the path (m), so that the first to go leads
  // and the rest come after it in a line, through a gap no wider than the
  // bunch. The spread the nodes had at `start` is drawn in over the first
  // `gather_length` metres of the lead's way. Empty: the nodes keep to the
  // centre with their offsets.
  std::vector<double> trail;
  double gather_length = 0;
  // The line drawn out only as the spread is drawn in (a throw: an end
  // held upright and lifted along itself was stretched 26% when the line
  // was laid on the whole spread from the start); otherwise laid on from
  // the start (a pass, whose way starts across the end).
  bool trail_grows = false;
  // Without target offsets: the held cloth turns about its centre by this
  // rotation (axis × angle in radians) as the drive goes, as a hand does
  // that throws an end over a shoulder. Zero: no turn.
  Vec3 turn = Vec3::Zero();
  // A wrap laid on round a ring: with it, every node follows the lay (the
  // waypoints and offsets are not used), starting from where it is at `start`.
  std::optional<Lay> lay;
  std::string verb;          // "pin", "fold", ... for reports
  SourceRef source;
};

// A check on the final drape, reported by name.
struct Expectation {
  enum class Kind { Covers, Bare, Wraps, Above, Below } kind = Kind::Covers;
  std::string text;                 // as written, e.g. "covers shoulder.left"
  std::string garment;
  std::vector<int> subject_nodes;   // empty: the whole garment
  std::string landmark;             // covers / bare / above / below / wraps (the ring)
  Landmark target;                  // resolved on the body
  int at_least = 1;                 // wraps
  SourceRef source;
};

// One statement's span of time, for progress lines ("lungi.drape:7 wrap ...").
struct Phase {
  double start = 0, end = 0;
  SourceRef source;
  bool settling = false;  // a `settle`: no hands on the cloth, it is left to itself
};

struct Schedule {
  std::string style;
  std::string title;
  std::string source_file;
  BodySpec body;
  std::vector<Garment> garments;
  std::vector<Track> tracks;        // sorted by (start, first node, id)
  std::vector<Phase> phases;
  std::vector<Expectation> expectations;
  double duration = 0;              // s: the run ends here
};

// Where the centre of a drive track is at time t, given where it was at the
// track's start (`start_centre`). Shared by the compiler (to plan) and the
// runtime (to play), so both agree on the curve and its easing.
Vec3 track_centre_at(const Track& track, const Vec3& start_centre, double t);
// The same curve, by distance along it: `start_centre` in front of the
// waypoints when the track starts from where its nodes are.
class TrackPath {
 public:
  TrackPath(const Track& track, const Vec3& start_centre);
  double length() const { return cum_.back(); }
  Vec3 at(double along) const;  // clamped to [0, length()]
 private:
  std::vector<Vec3> pts_;
  std::vector<double> cum_;
};
// Where a node of a trailing track (`Track::trail` not empty) is at
// progress s of its track: `spread` is its offset from the centre at the
// start.
Vec3 trail_point(const Track& track, const TrackPath& path, size_t node, const Vec3& spread, double s);
// The eased progress in [0, 1] of a track at time t (0 before start, 1 after end).
double track_progress(const Track& track, double t);

// The spiral of a `Lay`, measured along its top row: where each node of the
// lay is when a given length of cloth has been laid on.
class LayPath {
 public:
  explicit LayPath(const Lay& lay);
  // The node at cloth distance `distance` and depth `drop`, when `laid`
  // metres are on: on the spiral if it has been laid, else carried flat
  // straight on from the spiral's end.
  // `swing` turns the carried part about the vertical (radians, +y) where
  // it leaves the spiral: a lay starts from an end held out at an angle.
  Vec3 at(double laid, double distance, double drop, double swing = 0) const;
  // The horizontal direction the carried part leaves in, unswung, when `laid` m are on.
  Vec3 carry_direction(double laid) const;
  // The cloth length that goes `turns` times round beyond the band's end.
  double length_for_turns(double turns) const;

 private:
  double growth(double psi) const;
  Vec3 point(double psi, double scale = 1) const;  // a row, at angle psi past the band's end
  double psi_at(double s) const;

  Lay lay_;
  std::vector<double> psi_, cum_;  // arc length along the top row by angle
};

}  // namespace drape::sched
