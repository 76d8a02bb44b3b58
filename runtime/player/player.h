// The schedule player: turns each track of a schedule into attachments on
// the cloth solver, frame by frame, and reports what came out.
//
//   runtime::Play(schedule, body, patterns, options) -> DrapeResult
//
// The player never sees a syntax tree; it plays any schedule, compiled or
// loaded from JSON.
#pragma once
#include <array>
#include <atomic>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "compiler/pattern_info.h"
#include "compiler/schedule.h"
#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/collider.h"

namespace drape::runtime {

class Body;

struct Progress {
  double simulated = 0;         // s
  double duration = 0;          // s
  double wall = 0;              // s so far
  double substeps_per_second = 0;
  double eta = 0;               // s of wall time left (estimate)
  const sched::SourceRef* statement = nullptr;  // the statement being played, if any
};

// Wall time left, from the pace of the last few seconds rather than of the
// whole run: a drape's later statements (a tuck under layers, a throw) often
// play several times slower than the first, and an average over the run
// would promise seconds while minutes remain.
class EtaEstimator {
 public:
  explicit EtaEstimator(double window_s = 5.0) : window_(window_s) {}
  // Wall and simulated seconds so far, and the simulated duration.
  double update(double wall, double simulated, double duration);

 private:
  double window_;
  std::deque<std::pair<double, double>> recent_;  // (wall, simulated), oldest first
};

// Tells a run that has blown up from one that is merely working hard, by
// what every step for a while has looked like: some edge stretched to
// several times its length (before the strain clamp), or the cloth crushed
// into itself (more touching self-contact pairs than vertices) with edges
// at more than twice their length. A drape that blows up never settles, and
// each step costs more than the last (the lungi's fold went from 5 s to
// minutes for 0.3 s of cloth time; the Kshatriya dhoti's from 7 s to 81 s
// for 0.4 s, its edges between 2.8 and 4.6 times their length and 14 touching
// pairs a vertex), so the run stops and says where.
class RunawayWatch {
 public:
  explicit RunawayWatch(double strain = 3.0, double crushed_strain = 1.5, double seconds = 0.1)
      : strain_(strain), crushed_strain_(crushed_strain), seconds_(seconds) {}
  // The worst edge strain of a step, its touching self-contact pairs per
  // vertex and the step's length (s); true once every step for `seconds` on
  // end was past `strain`, or crushed and past `crushed_strain`.
  bool update(double worst_strain, double touching_per_vertex, double dt);
  double strain() const { return strain_; }

 private:
  double strain_, crushed_strain_, seconds_;
  double run_ = 0;  // s on end of runaway steps
};

// The statement a blow-up at cloth time `t` is blamed on: the one begun
// last, or, while the cloth settles, the last one before the settling (its
// hands left the cloth as it is). Null before the first statement.
const sched::SourceRef* blamed_statement(const std::vector<sched::Phase>& phases, double t, bool* settling);

enum class Quality { Draft, Normal, High };

struct PlayOptions {
  double frame_dt = 1.0 / 60.0;   // s between schedule updates of the attachments
  int threads = 0;                // 0: all cores
  Quality quality = Quality::Normal;
  bool self_collision = true;
  std::function<void(const Progress&)> progress;  // called a few times a second
  const std::atomic<bool>* cancel = nullptr;      // set to stop early (Ctrl-C)
  double record_fps = 0;          // > 0: keep the cloth at this frame rate (for --frames/--animate)
  double until = 0;               // > 0: stop after this much simulated time
};

struct ExpectationResult {
  std::string text;
  bool passed = false;
  std::string detail;
  sched::SourceRef source;
};

// A track that did not do what it said (its nodes stayed far from the target).
struct TrackProblem {
  int track = 0;  // 0: not one track's (the run blew up)
  sched::SourceRef source;
  std::string message;
  bool error = false;  // the drape failed (rather than a track falling short)
};

struct GarmentResult {
  std::string name;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector2d> uvs;   // flat pattern coordinates (m)
  std::vector<std::array<int, 3>> triangles;
  sched::Color color;
  std::vector<std::array<double, 3>> vertex_colors;  // with bands; empty when none
  std::vector<std::vector<Eigen::Vector3d>> frames;  // when record_fps > 0
};

struct DrapeResult {
  std::vector<GarmentResult> garments;
  bool cancelled = false;
  double wall_seconds = 0;
  double simulated_seconds = 0;
  long long substeps = 0;
  long long collision_builds = 0;          // self-contact candidate searches
  long long collision_repairs = 0;         // repairs of a search for the few vertices that left its boxes
  SolverStats::Phases solver_seconds;      // where the solver's time went
  size_t vertices = 0;
  size_t triangles = 0;
  double strain_max = 0, strain_mean = 0;
  double strain_limit = 0;
  Eigen::Vector3d strain_max_at = Eigen::Vector3d::Zero();  // middle of the most stretched edge
  int penetration_count = 0;
  double penetration_max_depth = 0;
  int self_intersections = 0;
  double kinetic_energy_end = 0;
  std::vector<ExpectationResult> expectations;
  std::vector<TrackProblem> problems;
  double record_fps = 0;
  double blew_up_at = -1;  // s of cloth time where the run stopped because the cloth blew up; < 0: it did not
};

// Plays `schedule` on `body` (the collider; must be the body the schedule was
// compiled against). `patterns` rebuilds each garment's mesh from its spec.
// Returns false with `error` for failures of the tool (a pattern that cannot
// be rebuilt, a schedule that does not match its pattern).
bool Play(const sched::Schedule& schedule, const Collider& body, PatternSource& patterns, const PlayOptions& options,
          DrapeResult* result, std::string* error);

// The end-of-run report as JSON (the keys documented in docs/report.md).
nlohmann::json report_json(const DrapeResult& r, const sched::Schedule& s);

}  // namespace drape::runtime
