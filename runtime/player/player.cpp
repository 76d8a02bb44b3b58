#include "runtime/player/player.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <tuple>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "compiler/schedule_io.h"
#include "runtime/player/expectations.h"
#include "runtime/solver/cloth_solver.h"
#include "runtime/solver/metrics.h"

namespace drape::runtime {

namespace {

// How much nearer than a path's first waypoint another must be to the nodes
// for them to join the path there (join_path).
constexpr double kJoinMargin = 0.05;

// A track while it plays: what it captured when it began.
struct LiveTrack {
  const sched::Track* track = nullptr;
  size_t offset = 0;        // of its garment's nodes in the merged solver mesh
  bool started = false;
  bool done = false;        // released and faded out
  Eigen::Vector3d start_centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> captured;  // offsets from the centre at start
  bool checked_reach = false;
  // The hands give: while the cloth at the held nodes is stretched past
  // what it can take, the track's clock stands still (the target waits),
  // and the rest of its path comes this much later. There is no limit: a
  // track that cannot go on waits until it is released, and is reported.
  double lag = 0;
  bool reported_lag = false;
  // How taut the cloth was at the held nodes when the track took hold of
  // them: a grip that already carries the cloth's weight (the toga's whole
  // length hangs from the band gathered on line C) starts stretched, and
  // the hands wait only for what their move adds to that.
  double start_strain = 0;
  // A lay: its spiral, and how far each node was at the start from where
  // the lay begins (faded out as the laying gets going).
  std::shared_ptr<const sched::LayPath> lay;
  double lay_swing = 0;
  std::vector<Eigen::Vector3d> lay_from;
  // A path from where the nodes are that the compiler planned from
  // elsewhere (it knows where a statement leaves its own nodes, not the
  // cloth they pull along), joined where it passes nearest to them.
  std::shared_ptr<const sched::Track> joined;
};

// The track with the waypoints before the one nearest `from` dropped, when
// that one is nearer than the first by more than `margin`: the nodes join
// the path there instead of going back to where the compiler thought they
// were. Null when the path is kept as it is.
std::shared_ptr<const sched::Track> join_path(const sched::Track& tr, const Eigen::Vector3d& from, double margin) {
  if (!tr.from_current || tr.waypoints.size() < 2 || tr.lay) return nullptr;
  size_t nearest = 0;
  for (size_t k = 1; k < tr.waypoints.size(); ++k)
    if ((tr.waypoints[k] - from).norm() < (tr.waypoints[nearest] - from).norm()) nearest = k;
  if (nearest == 0 || (tr.waypoints[nearest] - from).norm() > (tr.waypoints[0] - from).norm() - margin) return nullptr;
  auto joined = std::make_shared<sched::Track>(tr);
  joined->waypoints.erase(joined->waypoints.begin(), joined->waypoints.begin() + static_cast<std::ptrdiff_t>(nearest));
  return joined;
}

// The leg from where a small set of nodes is (a corner, a node the hand
// takes) to where the compiler's path for it begins, kept `clearance` out
// of the body. The compiler plans a path from where it thinks the nodes
// are, and knows that only for nodes its own statements moved: the straight
// leg from where the cloth has really carried them is one it never saw, and
// can run through the body (the toga's P_S was dragged through the left
// shoulder). Null when the leg is short or already clear. A set wider than
// `kApproachSpread` (a band round the waist, whose centre is in the body by
// design) keeps its path as it is.
constexpr double kApproachClearance = 0.04, kApproachSpread = 0.15, kApproachStep = 0.03;
std::shared_ptr<const sched::Track> approach_clear_of(const Collider& body, const sched::Track& path,
                                                       const Eigen::Vector3d& from,
                                                       const std::vector<Eigen::Vector3d>& spread) {
  if (!path.from_current || path.waypoints.empty() || path.lay) return nullptr;
  for (const auto& o : spread)
    if (o.norm() > kApproachSpread) return nullptr;
  const Eigen::Vector3d to = path.waypoints.front();
  const double length = (to - from).norm();
  if (length < 2 * kApproachStep) return nullptr;
  const int n = std::min(200, static_cast<int>(std::ceil(length / kApproachStep)));
  std::vector<Eigen::Vector3d> leg;
  bool moved = false;
  for (int k = 1; k < n; ++k) {
    Eigen::Vector3d p = from + (to - from) * (static_cast<double>(k) / n);
    for (int pass = 0; pass < 4; ++pass) {
      Eigen::Vector3d nrm;
      const double d = body.distance(p, &nrm);
      if (d >= kApproachClearance || nrm.squaredNorm() < 0.25) break;
      p += (kApproachClearance - d) * nrm.normalized();
      moved = true;
    }
    leg.push_back(p);
  }
  if (!moved) return nullptr;
  auto out = std::make_shared<sched::Track>(path);
  out->waypoints.insert(out->waypoints.begin(), leg.begin(), leg.end());
  return out;
}

// How much of the difference between where a lay's nodes were and where the
// lay starts is left at progress s: gone by a quarter of the way.
double lay_blend(double s) {
  const double x = std::min(1.0, s / 0.25);
  return 1 - x * x * (3 - 2 * x);
}

// Where each node of a track should be at time t (world).
void targets_at(const LiveTrack& lt, double t, std::vector<Eigen::Vector3d>* out) {
  const sched::Track& tr = *lt.track;
  double s = sched::track_progress(tr, t);
  out->resize(tr.nodes.size());
  if (tr.lay && lt.lay) {
    const double laid = s * tr.lay->length, keep = lay_blend(s);
    for (size_t i = 0; i < tr.nodes.size(); ++i)
      (*out)[i] = lt.lay->at(laid, tr.lay->distance[i], tr.lay->drop[i], keep * lt.lay_swing) + keep * lt.lay_from[i];
    return;
  }
  const sched::Track& path_of = lt.joined ? *lt.joined : tr;
  if (!tr.trail.empty()) {
    const sched::TrackPath path(path_of, lt.start_centre);
    for (size_t i = 0; i < tr.nodes.size(); ++i) (*out)[i] = sched::trail_point(tr, path, i, lt.captured[i], s);
    return;
  }
  Eigen::Vector3d c = sched::track_centre_at(path_of, lt.start_centre, t);
  const double angle = tr.turn.norm();
  const Eigen::Matrix3d turn =
      angle > 0 ? Eigen::AngleAxisd(s * angle, tr.turn / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  for (size_t i = 0; i < tr.nodes.size(); ++i) {
    Eigen::Vector3d off = lt.captured[i];
    if (!tr.target_offsets.empty()) off = (1 - s) * lt.captured[i] + s * tr.target_offsets[i];
    else if (angle > 0) off = turn * lt.captured[i];
    else if (!tr.keep_shape) off = (1 - s) * lt.captured[i];
    (*out)[i] = c + off;
  }
}

// The weight of a track's attachment at time t: 1 while it drives and holds,
// fading to 0 over `release_fade` after `release`.
double weight_at(const sched::Track& tr, double t) {
  if (t < tr.start) return 0;
  if (std::isinf(tr.release) || t < tr.release) return 1;
  if (tr.release_fade <= 0) return 0;
  double x = (t - tr.release) / tr.release_fade;
  if (x >= 1) return 0;
  // Smooth fade so a release never snaps.
  double e = x * x * (3 - 2 * x);
  return 1 - e;
}

ClothMaterial to_solver(const sched::Material& m) {
  ClothMaterial c;
  c.density = m.density;
  c.stretch_warp = m.stretch_warp;
  c.stretch_weft = m.stretch_weft;
  c.shear = m.shear;
  c.bending = m.bending;
  c.strain_limit = m.strain_limit;
  c.friction = m.friction;
  c.damping = m.damping;
  c.thickness = m.thickness;
  return c;
}

std::array<double, 3> color_of(const sched::Color& c) { return {c.r, c.g, c.b}; }

// DRAPE_TRACE: the most stretched edges at the end, where they are in the
// pattern and in the world, and how far each end is from the body.
void trace_worst_edges(const std::vector<Eigen::Vector2d>& rest_uv, const std::vector<Eigen::Vector3d>& pos,
                       const std::vector<std::array<int, 3>>& tris, const Collider& body) {
  std::vector<std::tuple<double, int, int>> worst;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const int lo = std::min(t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]);
      const int hi = std::max(t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]);
      const double rest = (rest_uv[static_cast<size_t>(lo)] - rest_uv[static_cast<size_t>(hi)]).norm();
      if (rest > 0) worst.emplace_back((pos[static_cast<size_t>(lo)] - pos[static_cast<size_t>(hi)]).norm() / rest - 1, lo, hi);
    }
  std::sort(worst.rbegin(), worst.rend());
  worst.erase(std::unique(worst.begin(), worst.end()), worst.end());
  for (size_t k = 0; k < std::min<size_t>(12, worst.size()); ++k) {
    const auto [strain, ia, ib] = worst[k];
    const Eigen::Vector3d& pa = pos[static_cast<size_t>(ia)];
    const Eigen::Vector3d& pb = pos[static_cast<size_t>(ib)];
    const Eigen::Vector2d& ua = rest_uv[static_cast<size_t>(ia)];
    const Eigen::Vector2d& ub = rest_uv[static_cast<size_t>(ib)];
    std::fprintf(stderr,
                 "trace edge %d-%d strain=%.3f uv=(%.3f,%.3f)-(%.3f,%.3f) a=(%.3f,%.3f,%.3f) d=%.4f "
                 "b=(%.3f,%.3f,%.3f) d=%.4f\n",
                 ia, ib, strain, ua.x(), ua.y(), ub.x(), ub.y(), pa.x(), pa.y(), pa.z(), body.distance(pa, nullptr),
                 pb.x(), pb.y(), pb.z(), body.distance(pb, nullptr));
  }
}

}  // namespace

double EtaEstimator::update(double wall, double simulated, double duration) {
  recent_.emplace_back(wall, simulated);
  while (recent_.size() > 2 && recent_[1].first <= wall - window_) recent_.pop_front();
  const auto [wall0, simulated0] = recent_.front();
  const double left = std::max(0.0, duration - simulated);
  // Too short a span says little yet: the pace of the whole run so far.
  if (wall - wall0 < 0.5 * window_ || simulated - simulated0 <= 0.0)
    return simulated > 0.0 ? wall * left / simulated : 0.0;
  return (wall - wall0) * left / (simulated - simulated0);
}

bool RunawayWatch::update(double worst_strain, double touching_per_vertex, double dt) {
  const bool runaway = worst_strain > strain_ || (touching_per_vertex > 1.0 && worst_strain > crushed_strain_);
  run_ = runaway ? run_ + dt : 0.0;
  return run_ >= seconds_ - 1e-9;
}

const sched::SourceRef* blamed_statement(const std::vector<sched::Phase>& phases, double t, bool* settling) {
  auto is_settle = [](const sched::Phase& ph) { return ph.settling; };
  const sched::Phase* last = nullptr;
  const sched::Phase* acting = nullptr;  // the last begun that is not a settle
  for (const auto& ph : phases)
    if (ph.start <= t + 1e-9) {
      last = &ph;
      if (!is_settle(ph)) acting = &ph;
    }
  if (settling) *settling = last && is_settle(*last) && acting;
  if (last && is_settle(*last) && acting) return &acting->source;
  return last ? &last->source : nullptr;
}

bool Play(const sched::Schedule& schedule, const Collider& body, PatternSource& patterns, const PlayOptions& options,
          DrapeResult* result, std::string* error) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  DrapeResult& r = *result;
  r = DrapeResult{};
  if (schedule.garments.empty()) {
    if (error) *error = "the schedule has no garment";
    return false;
  }
  // Merge every garment into one solver mesh.
  ClothMesh mesh;
  std::vector<size_t> offsets;
  std::vector<std::unique_ptr<PatternInfo>> pats;
  for (const auto& g : schedule.garments) {
    auto pat = patterns.make(g.pattern, error);
    if (!pat) return false;
    if (pat->node_count() != g.initial_positions.size()) {
      if (error)
        *error = fmt::format("garment `{}`: the schedule has {} nodes but its pattern has {}", g.name,
                             g.initial_positions.size(), pat->node_count());
      return false;
    }
    size_t off = mesh.positions.size();
    offsets.push_back(off);
    for (size_t i = 0; i < pat->node_count(); ++i) {
      mesh.positions.push_back(g.initial_positions[i]);
      mesh.rest_uv.push_back(pat->node_uv(i));
    }
    for (const auto& t : pat->triangles())
      mesh.triangles.push_back({t[0] + static_cast<int>(off), t[1] + static_cast<int>(off), t[2] + static_cast<int>(off)});
    pats.push_back(std::move(pat));
  }
  const sched::Material& mat = schedule.garments.front().material;
  SolverOptions so;
  so.threads = options.threads;
  so.self_collision = options.self_collision;
  switch (options.quality) {
    case Quality::Draft: so.min_substeps = 2; so.max_substeps = 16; break;
    case Quality::Normal: so.min_substeps = 4; so.max_substeps = 48; break;
    case Quality::High: so.min_substeps = 8; so.max_substeps = 96; break;
  }
  // How deep an overlap one self-contact pair undoes in a substep
  // (SolverOptions::self_contact_push_substeps says why draft differs).
  so.self_contact_push_substeps = options.quality == Quality::Draft ? 4.0 : 2.0;
  std::vector<Eigen::Vector2d> rest_uv = mesh.rest_uv;
  std::vector<std::array<int, 3>> tris = mesh.triangles;
  ClothSolver solver(std::move(mesh), to_solver(mat), so);
  solver.add_collider(&body);

  // Edges at each node with their rest lengths, to see when a track overstretches the cloth.
  std::vector<std::vector<std::pair<int, double>>> edges_at(rest_uv.size());
  for (const auto& t : tris) {
    for (int e = 0; e < 3; ++e) {
      int i = t[static_cast<size_t>(e)], j = t[static_cast<size_t>((e + 1) % 3)];
      double l = (rest_uv[static_cast<size_t>(i)] - rest_uv[static_cast<size_t>(j)]).norm();
      edges_at[static_cast<size_t>(i)].emplace_back(j, l);
      edges_at[static_cast<size_t>(j)].emplace_back(i, l);
    }
  }
  std::map<std::string, size_t> garment_offset;
  for (size_t i = 0; i < schedule.garments.size(); ++i) garment_offset[schedule.garments[i].name] = offsets[i];
  std::vector<LiveTrack> live;
  for (const auto& t : schedule.tracks) {
    auto it = garment_offset.find(t.garment);
    if (it == garment_offset.end()) {
      if (error) *error = fmt::format("track {} names an unknown garment `{}`", t.id, t.garment);
      return false;
    }
    LiveTrack lt;
    lt.track = &t;
    lt.offset = it->second;
    for (int n : t.nodes) {
      if (n < 0 || static_cast<size_t>(n) >= solver.positions().size()) {
        if (error) *error = fmt::format("track {} drives node {}, which its garment does not have", t.id, n);
        return false;
      }
    }
    live.push_back(std::move(lt));
  }

  const double dt = options.frame_dt;
  const double T = options.until > 0 ? std::min(schedule.duration, options.until) : schedule.duration;
  int frames = static_cast<int>(std::ceil(T / dt - 1e-9));
  double next_record = 0;
  std::vector<std::vector<Eigen::Vector3d>> recorded;
  auto record = [&](double t) {
    if (options.record_fps <= 0) return;
    while (next_record <= t + 1e-9) {
      recorded.push_back(solver.positions());
      next_record += 1.0 / options.record_fps;
    }
  };
  record(0);
  std::vector<Eigen::Vector3d> a, b;
  // The largest strain, now, of the edges at a node of the merged mesh.
  auto strain_at = [&](size_t i) {
    const auto& p = solver.positions();
    double worst = 0;
    for (const auto& [j, l] : edges_at[i])
      if (l > 0) worst = std::max(worst, (p[i] - p[static_cast<size_t>(j)]).norm() / l - 1);
    return worst;
  };
  // How taut the cloth is at a track's held nodes: the mean of strain_at
  // over them (one stray edge does not stop a hand; a pull felt all along
  // the grip does).
  auto held_strain = [&](const LiveTrack& lt) {
    double sum = 0;
    for (int n : lt.track->nodes) sum += strain_at(lt.offset + static_cast<size_t>(n));
    return lt.track->nodes.empty() ? 0.0 : sum / static_cast<double>(lt.track->nodes.size());
  };
  // Past this, on cloth that was slack where they took hold, the hands
  // wait; a finished track still this taut at a node is reported as pulling
  // the cloth too long.
  const double yield_strain = 2 * mat.strain_limit + 0.02;
  // Where a track's hands give: that much more than the grip had when the
  // track took hold. (Allowing only the strain limit more than that, the
  // toga's band stopped short of the left shoulder again, 2.9 s waited, and
  // blew up at 7.2 s; a tuck chained after a pass, which takes over a grip
  // the pass left taut, now pulls further before it waits: the tucked-back
  // dhoti's worst edge went from 67 % to 117 % at 5 cm.)
  auto gives_at = [&](const LiveTrack& lt) { return yield_strain + lt.start_strain; };
  // How far the hands of a track let the cloth stretch, in words.
  auto give_text = [&](const LiveTrack& lt) {
    const double at = gives_at(lt) * 100;
    if (lt.start_strain < 0.005) return fmt::format("{:.0f}%", at);
    return fmt::format("{:.0f}% (it was {:.0f}% long there when they took hold)", at, lt.start_strain * 100);
  };
  auto last_progress = Clock::now();
  EtaEstimator eta;
  RunawayWatch runaway;
  // DRAPE_TRACE=1 prints the solver's state after every frame (for profiling),
  // and counts the crossing triangle pairs every DRAPE_TRACE_CROSSINGS-th
  // frame (30 unless set: the count is costly, and a blow-up that starts
  // and settles between two counts is easy to miss).
  const bool trace = std::getenv("DRAPE_TRACE") != nullptr;
  const int crossings_every = [] {
    const char* every = std::getenv("DRAPE_TRACE_CROSSINGS");
    const int n = every ? std::atoi(every) : 0;
    return n > 0 ? n : 30;
  }();
  for (int k = 0; k < frames; ++k) {
    if (options.cancel && options.cancel->load()) {
      r.cancelled = true;
      break;
    }
    double t0 = k * dt, t1 = std::min(T, (k + 1) * dt);
    const auto& pos = solver.positions();
    for (auto& lt : live) {
      const sched::Track& tr = *lt.track;
      if (lt.done || t1 <= tr.start) continue;
      if (!lt.started) {
        // Capture where the nodes are now: the path starts here and the set keeps its shape.
        lt.started = true;
        lt.start_centre.setZero();
        for (int n : tr.nodes) lt.start_centre += pos[lt.offset + static_cast<size_t>(n)];
        lt.start_centre /= static_cast<double>(tr.nodes.size());
        for (int n : tr.nodes) lt.captured.push_back(pos[lt.offset + static_cast<size_t>(n)] - lt.start_centre);
        lt.start_strain = held_strain(lt);
        if (!tr.from_current && !tr.waypoints.empty()) lt.start_centre = tr.waypoints.front();
        lt.joined = join_path(tr, lt.start_centre, kJoinMargin);
        if (auto clear = approach_clear_of(body, lt.joined ? *lt.joined : tr, lt.start_centre, lt.captured)) lt.joined = clear;
        if (tr.lay) {
          lt.lay = std::make_shared<const sched::LayPath>(*tr.lay);
          // The end is held out straight at some angle from the spiral's
          // tangent: it swings round to it as the laying starts (a turn,
          // not a blend, which would crumple it), and what is left over
          // (nodes pushed clear of the body) fades out.
          size_t far = 0;
          for (size_t i = 0; i < tr.nodes.size(); ++i)
            if (tr.lay->distance[i] - 1e-3 * tr.lay->drop[i] > tr.lay->distance[far] - 1e-3 * tr.lay->drop[far]) far = i;
          Eigen::Vector3d out = pos[lt.offset + static_cast<size_t>(tr.nodes[far])] - lt.lay->at(0, 0, tr.lay->drop[far]);
          out.y() = 0;
          const Eigen::Vector3d along = lt.lay->carry_direction(0);
          if (out.norm() > 1e-6) lt.lay_swing = std::atan2(along.z() * out.x() - along.x() * out.z(), along.dot(out));
          for (size_t i = 0; i < tr.nodes.size(); ++i)
            lt.lay_from.push_back(pos[lt.offset + static_cast<size_t>(tr.nodes[i])] -
                                  lt.lay->at(0, tr.lay->distance[i], tr.lay->drop[i], lt.lay_swing));
        }
        // A target inside the body cannot be reached: say so, with the
        // statement. Node by node: the centre of a set that goes round the
        // body (a band round the waist) is inside it by design.
        targets_at(lt, tr.end, &b);
        double deepest = 0;
        for (const auto& q : b) deepest = std::min(deepest, body.distance(q, nullptr));
        if (deepest < -0.01) {
          r.problems.push_back({tr.id, tr.source,
                                fmt::format("the target of `{}` is {:.1f} cm inside the body", tr.verb, -100 * deepest)});
        }
      }
      double w0 = weight_at(tr, std::max(t0, tr.start));
      double w1 = weight_at(tr, t1);
      double w = std::min(w0, w1) > 0 ? std::max(w0, w1) : 0;
      if (w <= 0 && t1 >= tr.release) {
        for (int n : tr.nodes) solver.detach(static_cast<int>(lt.offset) + n);
        lt.done = true;
        continue;
      }
      const double te0 = std::max(t0, tr.start) - lt.lag;
      if (tr.verb != "place" && te0 < tr.end &&
          held_strain(lt) > gives_at(lt)) {
        lt.lag += t1 - std::max(t0, tr.start);
      }
      const double te1 = t1 - lt.lag;
      if (!lt.reported_lag && lt.lag >= 0.5 && (te1 >= tr.end || t1 + (t1 - t0) >= tr.release)) {
        lt.reported_lag = true;
        r.problems.push_back({tr.id, tr.source,
                              fmt::format("`{}` waited {:.1f} s in all where the cloth was taut (the hands gave rather "
                                          "than stretch it more than {}): give it more cloth or more time",
                                          tr.verb, lt.lag, give_text(lt))});
      }
      targets_at(lt, te0, &a);
      targets_at(lt, te1, &b);
      // Cloth slid along a limb rides on it: no target of a slide is deeper
      // in the body than the cloth's thickness. A held node is pinned hard,
      // so the toga's band, carried up the arm with its shape kept and part
      // of it in the arm, pressed the cloth round it against the body's
      // contact until it blew up (at the elbow, 5.4 s into the toga at
      // 5 cm). Only a slide's: lifting every hand's target out of the body
      // along its normal sent the nodes of a pass between the legs to
      // either side of a thigh (the tucked-back dhoti blew up at 4.4 s).
      if (tr.verb == "slide")
        for (auto* set : {&a, &b})
          for (auto& q : *set) {
            Eigen::Vector3d nrm;
            const double d = body.distance(q, &nrm);
            if (d < mat.thickness && nrm.squaredNorm() > 0.25) q += (mat.thickness - d) * nrm.normalized();
          }
      // DRAPE_TRACE_TRACK=ID: where that track wants its nodes and where they are, every 6th frame.
      if (std::getenv("DRAPE_TRACE_TRACK") && std::atoi(std::getenv("DRAPE_TRACE_TRACK")) == tr.id && k % 6 == 0) {
        Eigen::Vector3d tc = Eigen::Vector3d::Zero(), ac = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < tr.nodes.size(); ++i) {
          tc += b[i];
          ac += pos[lt.offset + static_cast<size_t>(tr.nodes[i])];
        }
        tc /= static_cast<double>(tr.nodes.size());
        ac /= static_cast<double>(tr.nodes.size());
        std::fprintf(stderr, "track %d t=%.2f lag=%.2f w=%.2f target (%.2f %.2f %.2f) at (%.2f %.2f %.2f) held strain %.3f\n", tr.id, t1,
                     lt.lag, w, tc.x(), tc.y(), tc.z(), ac.x(), ac.y(), ac.z(), held_strain(lt));
      }
      for (size_t i = 0; i < tr.nodes.size(); ++i) solver.attach(static_cast<int>(lt.offset) + tr.nodes[i], a[i], b[i], w);
      // When the drive ends, check that the nodes got there.
      if (!lt.checked_reach && te1 >= tr.end + 0.3 && (std::isinf(tr.release) || tr.release > t1)) {
        lt.checked_reach = true;
        targets_at(lt, te1, &b);
        double worst = 0;
        for (size_t i = 0; i < tr.nodes.size(); ++i)
          worst = std::max(worst, (pos[lt.offset + static_cast<size_t>(tr.nodes[i])] - b[i]).norm());
        double strain = 0;
        for (int n : tr.nodes) strain = std::max(strain, strain_at(lt.offset + static_cast<size_t>(n)));
        if (strain > gives_at(lt)) {
          r.problems.push_back({tr.id, tr.source,
                                fmt::format("`{}` pulls the cloth {:.0f}% long where it holds it (the limit is {:.0f}%): "
                                            "the target is farther than the cloth can reach",
                                            tr.verb, strain * 100, mat.strain_limit * 100)});
        } else if (worst > 0.05) {
          r.problems.push_back({tr.id, tr.source,
                                fmt::format("`{}` did not reach its target: nodes stayed {:.0f} cm away (the cloth "
                                            "would have to tear, or the body is in the way)",
                                            tr.verb, worst * 100)});
        }
      }
    }
    solver.step(t1 - t0);
    if (trace) {
      const SolverStats& st = solver.stats();
      int crossings = -1;
      if (k % crossings_every == 0) {
        const auto pairs = self_intersecting_pairs(solver.positions(), tris);
        crossings = static_cast<int>(pairs.size());
        for (size_t q = 0; q < std::min<size_t>(pairs.size(), 6); ++q) {
          const auto& ta = tris[static_cast<size_t>(pairs[q].first)];
          const auto& tb = tris[static_cast<size_t>(pairs[q].second)];
          const Eigen::Vector3d& pa = solver.positions()[static_cast<size_t>(ta[0])];
          std::fprintf(stderr, "trace crossing uv (%.3f,%.3f) x (%.3f,%.3f) at (%.3f,%.3f,%.3f)\n",
                       rest_uv[static_cast<size_t>(ta[0])].x(), rest_uv[static_cast<size_t>(ta[0])].y(),
                       rest_uv[static_cast<size_t>(tb[0])].x(), rest_uv[static_cast<size_t>(tb[0])].y(), pa.x(), pa.y(),
                       pa.z());
        }
      }
      const auto& ph = st.seconds;
      std::fprintf(stderr,
                   "trace t=%.3f wall=%.2f substeps=%d builds=%lld repairs=%lld pairs=%d ee=%d active=%d strain=%.3f crossings=%d "
                   "stray=%d | s: predict %.1f stretch %.1f bend %.1f tether %.1f limit %.1f contact %.1f self %.1f search %.1f "
                   "untangle %.1f\n",
                   t1, std::chrono::duration<double>(Clock::now() - wall_start).count(), st.last_substeps,
                   st.collision_builds, st.collision_repairs, st.self_contact_pairs, st.edge_edge_pairs, st.active_self_contacts,
                   st.max_strain_before_limit, crossings, st.stray_vertices, ph.predict, ph.stretch, ph.bending,
                   ph.tethers, ph.strain_limit, ph.contact, ph.self_contact, ph.self_search, ph.untangle);
    }
    record(t1);
    r.simulated_seconds = t1;
    const double touching_per_vertex = static_cast<double>(solver.stats().active_self_contacts) /
                                       static_cast<double>(std::max<size_t>(1, solver.positions().size()));
    if (runaway.update(solver.stats().max_strain_before_limit, touching_per_vertex, t1 - t0)) {
      r.blew_up_at = t1;
      bool settling = false;
      const sched::SourceRef* blamed = blamed_statement(schedule.phases, t1, &settling);
      const sched::SourceRef at = blamed ? *blamed : sched::SourceRef{schedule.source_file, 0, 0, ""};
      r.problems.push_back({0, at,
                            fmt::format("the cloth blew up at {:.2f} s of cloth time{} (its edges stretched to several "
                                        "times their length, step after step), so the run stopped there: give this "
                                        "statement more time (`over`), or less cloth to push into one place",
                                        t1, settling ? ", while it settled after this statement" : ""),
                            true});
      break;
    }
    if (options.progress && (Clock::now() - last_progress > std::chrono::milliseconds(250) || k + 1 == frames)) {
      last_progress = Clock::now();
      Progress p;
      p.simulated = t1;
      p.duration = T;
      p.wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
      p.substeps_per_second = p.wall > 0 ? static_cast<double>(solver.stats().substeps) / p.wall : 0;
      p.eta = eta.update(p.wall, t1, T);
      for (const auto& ph : schedule.phases)
        if (ph.start <= t1 && t1 <= ph.end + 1e-9) p.statement = &ph.source;
      options.progress(p);
    }
  }

  // Tracks the run ended on while they still waited for the cloth to give.
  for (auto& lt : live) {
    const sched::Track& tr = *lt.track;
    if (!lt.started || lt.done || lt.checked_reach || lt.reported_lag || lt.lag <= 0) continue;
    if (r.simulated_seconds - lt.lag >= tr.end) continue;
    r.problems.push_back({tr.id, tr.source,
                          fmt::format("`{}` stopped short: the hands waited {:.1f} s rather than stretch the cloth more "
                                      "than {}, and the target is farther than the cloth can reach",
                                      tr.verb, lt.lag, give_text(lt))});
  }

  // Gather the result per garment, with the strain settled within its limit.
  {
    const auto settle_start = Clock::now();
    const int rounds = solver.settle_strain();
    if (trace)
      std::fprintf(stderr, "trace settle rounds=%d wall=%.2f\n", rounds,
                   std::chrono::duration<double>(Clock::now() - settle_start).count());
  }
  const auto& final_pos = solver.positions();
  for (size_t gi = 0; gi < schedule.garments.size(); ++gi) {
    const auto& g = schedule.garments[gi];
    GarmentResult gr;
    gr.name = g.name;
    gr.color = g.color;
    size_t off = offsets[gi];
    size_t n = pats[gi]->node_count();
    for (size_t i = 0; i < n; ++i) {
      gr.positions.push_back(final_pos[off + i]);
      gr.uvs.push_back(pats[gi]->node_uv(i));
    }
    gr.triangles = pats[gi]->triangles();
    if (!g.bands.empty()) {
      for (size_t i = 0; i < n; ++i) {
        Eigen::Vector2d uv = gr.uvs[i];
        sched::Color c = g.color;
        for (const auto& band : g.bands)
          if (uv.x() >= band.u_min && uv.x() <= band.u_max && uv.y() >= band.v_min && uv.y() <= band.v_max) c = band.color;
        gr.vertex_colors.push_back(color_of(c));
      }
    }
    for (const auto& fr : recorded) gr.frames.emplace_back(fr.begin() + static_cast<long>(off), fr.begin() + static_cast<long>(off + n));
    r.garments.push_back(std::move(gr));
  }
  r.record_fps = options.record_fps;
  r.substeps = solver.stats().substeps;
  r.collision_builds = solver.stats().collision_builds;
  r.collision_repairs = solver.stats().collision_repairs;
  r.solver_seconds = solver.stats().seconds;
  r.vertices = final_pos.size();
  r.triangles = tris.size();
  StrainStats st = edge_strain_stats(rest_uv, final_pos, tris);
  r.strain_max = st.max;
  r.strain_mean = st.mean;
  if (trace) trace_worst_edges(rest_uv, final_pos, tris, body);
  if (st.worst_a >= 0) {
    r.strain_max_at = 0.5 * (final_pos[static_cast<size_t>(st.worst_a)] + final_pos[static_cast<size_t>(st.worst_b)]);
  }
  r.strain_limit = mat.strain_limit;
  PenetrationStats ps = penetration_stats(final_pos, body, mat.thickness);
  r.penetration_count = ps.count;
  r.penetration_max_depth = ps.max_depth;
  r.self_intersections = count_self_intersections(final_pos, tris);
  r.kinetic_energy_end = solver.kinetic_energy();
  for (const auto& e : schedule.expectations) {
    size_t gi = 0;
    for (size_t i = 0; i < schedule.garments.size(); ++i)
      if (schedule.garments[i].name == e.garment) gi = i;
    r.expectations.push_back(evaluate_expectation(e, r.garments[gi].positions, r.garments[gi].triangles, body));
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return true;
}

nlohmann::json report_json(const DrapeResult& r, const sched::Schedule& s) {
  nlohmann::json j;
  j["style"] = s.style;
  j["title"] = s.title;
  j["source_file"] = s.source_file;
  j["completed"] = !r.cancelled && r.blew_up_at < 0;
  // To the microsecond: a frame's time is a sum of frame lengths (7.050000000000001).
  j["blew_up_at_s"] = r.blew_up_at < 0 ? nlohmann::json(nullptr) : nlohmann::json(std::round(r.blew_up_at * 1e6) / 1e6);
  j["wall_seconds"] = r.wall_seconds;
  j["simulated_seconds"] = r.simulated_seconds;
  j["substeps"] = r.substeps;
  {
    const auto& t = r.solver_seconds;
    j["solver_seconds"] = {{"predict", t.predict},           {"stretch", t.stretch},
                           {"bending", t.bending},           {"tethers", t.tethers},
                           {"strain_limit", t.strain_limit}, {"contact", t.contact},
                           {"self_contact", t.self_contact}, {"self_contact_search", t.self_search}};
    j["self_contact_searches"] = r.collision_builds;
    j["self_contact_repairs"] = r.collision_repairs;
  }
  j["vertices"] = r.vertices;
  j["triangles"] = r.triangles;
  j["strain"] = {{"max", r.strain_max},
                {"mean", r.strain_mean},
                {"limit", r.strain_limit},
                {"max_at_m", {r.strain_max_at.x(), r.strain_max_at.y(), r.strain_max_at.z()}}};
  j["penetration"] = {{"count", r.penetration_count}, {"max_depth_m", r.penetration_max_depth}};
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& g : r.garments)
    for (const auto& p : g.positions) lowest = std::min(lowest, p.y());
  j["lowest_y_m"] = std::isfinite(lowest) ? nlohmann::json(lowest) : nlohmann::json(nullptr);
  j["self_intersections"] = r.self_intersections;
  j["kinetic_energy_end"] = r.kinetic_energy_end;
  j["expectations"] = nlohmann::json::array();
  for (const auto& e : r.expectations) {
    j["expectations"].push_back({{"text", e.text},
                                 {"passed", e.passed},
                                 {"detail", e.detail},
                                 {"source", fmt::format("{}:{}", e.source.file, e.source.line)}});
  }
  j["problems"] = nlohmann::json::array();
  for (const auto& p : r.problems) {
    j["problems"].push_back({{"track", p.track},
                             {"source", fmt::format("{}:{}", p.source.file, p.source.line)},
                             {"statement", p.source.text},
                             {"message", p.message}});
  }
  return j;
}

}  // namespace drape::runtime
