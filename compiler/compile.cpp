#include "compiler/compile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "compiler/paths.h"
#include "compiler/suggest.h"
#include "compiler/units.h"
#include "compiler/values.h"
#include "lang/parse.h"

namespace drape::compiler {

std::string describe_value(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Error: return "an invalid value";
    case Value::Kind::Quantity: return fmt::format("{} (`{}`)", describe(v.quantity.dim), format_quantity(v.quantity));
    case Value::Kind::String: return fmt::format("a string (\"{}\")", v.text);
    case Value::Kind::Color: return "a colour";
    case Value::Kind::Selection: return fmt::format("a selection of {} nodes of `{}`", v.selection.nodes.size(), v.selection.garment);
    case Value::Kind::Landmark: return fmt::format("a landmark (`{}`)", v.text);
    case Value::Kind::Material: return fmt::format("a material (`{}`)", v.material.name);
    case Value::Kind::Word: return fmt::format("the word `{}`", v.text);
  }
  return "a value";
}

namespace {

using ast::Expr;

// ------------------------------------------------------------------ tables

struct ParamSpec {
  std::string name;
  Dimension dim;
  bool required = false;
  double default_si = 0;
};

struct ConstructorSpec {
  std::string name;
  std::vector<ParamSpec> params;  // positional order
};

const std::vector<ConstructorSpec>& pattern_constructors() {
  static const std::vector<ConstructorSpec> table = {
      {"rectangle",
       {{"width", Dimension::length(), true, 0},
        {"height", Dimension::length(), true, 0},
        {"resolution", Dimension::length(), false, 0.02}}},
      {"toga_pattern",
       {{"diameter", Dimension::length(), false, 6.0},
        {"fraction", Dimension::none(), false, 0.4},
        {"columns", Dimension::none(), false, 8},
        {"column_width", Dimension::length(), false, 0.2},
        {"nodes_on_c", Dimension::none(), false, 8},
        {"line_c", Dimension::length(), false, 1.0},
        {"shoulder_distance", Dimension::length(), false, 0},
        {"hip_distance", Dimension::length(), false, 0},
        {"resolution", Dimension::length(), false, 0.03}}},
  };
  return table;
}

const ConstructorSpec& fabric_constructor() {
  static const ConstructorSpec spec = {
      "fabric",
      {{"density", Dimension::areal_density(), true, 0},
       {"stretch_warp", Dimension::stiffness(), false, 2.0e4},
       {"stretch_weft", Dimension::stiffness(), false, 2.0e4},
       {"shear", Dimension::stiffness(), false, 1.0e3},
       {"bending", Dimension::bending(), false, 1.0e-5},
       {"strain_limit", Dimension::none(), false, 0.05},
       {"friction", Dimension::none(), false, 0.4},
       {"damping", Dimension::none(), false, 0.02},
       {"thickness", Dimension::length(), false, 0.002}}};
  return spec;
}

// Simple solids and presets for `body ...`.
const std::vector<ConstructorSpec>& body_constructors() {
  static const std::vector<ConstructorSpec> table = {
      {"preset", {}},
      {"file", {}},
      {"sphere",
       {{"radius", Dimension::length(), true, 0},
        {"center_x", Dimension::length(), false, 0},
        {"center_y", Dimension::length(), false, 0},
        {"center_z", Dimension::length(), false, 0}}},
      {"box",
       {{"width", Dimension::length(), true, 0},
        {"height", Dimension::length(), true, 0},
        {"depth", Dimension::length(), true, 0},
        {"center_x", Dimension::length(), false, 0},
        {"center_y", Dimension::length(), false, 0},
        {"center_z", Dimension::length(), false, 0}}},
      {"cylinder",
       {{"radius", Dimension::length(), true, 0},
        {"height", Dimension::length(), true, 0},
        {"center_x", Dimension::length(), false, 0},
        {"center_y", Dimension::length(), false, 0},
        {"center_z", Dimension::length(), false, 0}}},
      {"disc", {{"radius", Dimension::length(), true, 0}, {"height", Dimension::length(), true, 0}}},
      {"plane", {{"height", Dimension::length(), false, 0}}},
  };
  return table;
}

const std::map<std::string, sched::Color>& named_colors() {
  static const std::map<std::string, sched::Color> table = {
      {"white", {1, 1, 1}},           {"ivory", {0.96, 0.94, 0.86}},     {"cream", {0.94, 0.91, 0.82}},
      {"black", {0.05, 0.05, 0.05}},  {"grey", {0.5, 0.5, 0.5}},         {"gray", {0.5, 0.5, 0.5}},
      {"red", {0.75, 0.12, 0.1}},     {"maroon", {0.5, 0.08, 0.1}},      {"purple", {0.42, 0.1, 0.45}},
      {"tyrian", {0.4, 0.02, 0.24}},  {"saffron", {0.96, 0.6, 0.15}},    {"orange", {0.93, 0.45, 0.1}},
      {"yellow", {0.95, 0.8, 0.2}},   {"gold", {0.83, 0.66, 0.22}},      {"green", {0.15, 0.5, 0.25}},
      {"blue", {0.15, 0.3, 0.65}},    {"indigo", {0.2, 0.15, 0.45}},     {"brown", {0.45, 0.3, 0.18}},
      {"ochre", {0.8, 0.55, 0.2}},    {"madder", {0.7, 0.2, 0.15}},      {"pink", {0.92, 0.6, 0.65}},
  };
  return table;
}

// A wrap without `over` takes this long for each turn it goes round.
constexpr double kWrapSecondsPerTurn = 2.5;

// A wrapped end tucked `at` a place farther than this from where it comes
// round (round the body, not down it) gets a warning (D0509).
constexpr double kTuckAtReach = 0.15;

// A tuck at a place where cloth is already tucked in (and held) goes in
// this far beside it, centre to centre, on its own cloth's side: two grips
// pinned at one point hold two layers of cloth where there is room for one.
// (Both of the Kshatriya dhoti's knots went to the front of the waist: the
// cloth round them was flung at up to 40 m/s, a draft took 120 s instead of
// 50, and the cloth still moved at the end.)
constexpr double kTuckBeside = 0.05;

// What a `tuck` at a point takes in goes in as it lies when it is at most
// this far across (a handful), and is drawn together to this across when it
// is wider (a whole edge). Until 2026-12-25 it was pinched to a quarter of
// its size whatever its size: the Kshatriya's knots (13 nodes, 9 to 10 cm
// across at 2 and 5 cm) held a patch squeezed to a quarter, the row under each was
// pulled 50-90 % long round it, the substeps went to their cap, and at
// normal quality 7 s of cloth took 244 s (with the knots as they lie: the
// whole run, 19.5 s of cloth, 233 s).
constexpr double kTuckHandful = 0.15;

// How far out from the body a `pass` lays the top of the end at its place
// (two thicknesses and a centimetre: clear of the cloth already there).
constexpr double kPassLaidOut(double thickness) { return thickness * 2 + 0.01; }

// Which clauses each verb takes, and which it needs.
struct VerbSpec {
  ast::Verb verb;
  std::string name;
  std::vector<std::string> clauses;
  double default_duration;
};

const std::vector<VerbSpec>& verb_specs() {
  static const std::vector<VerbSpec> table = {
      {ast::Verb::Place, "place", {"around", "at", "leaving", "flare", "clearance"}, 0},
      {ast::Verb::Fold, "fold", {"every", "lift", "step", "toward", "over", "at"}, 3},
      {ast::Verb::Pleat, "pleat", {"count", "depth", "at", "over", "width"}, 3},
      {ast::Verb::Slide, "slide", {"along", "to", "clearance", "over", "at"}, 3},
      {ast::Verb::Wrap, "wrap", {"around", "turns", "direction", "clearance", "over", "at"}, 0},
      {ast::Verb::Pass, "pass", {"between legs", "to", "clearance", "over", "at"}, 3},
      {ast::Verb::Lift, "lift", {"to", "by", "over", "at"}, 2},
      {ast::Verb::Tuck, "tuck", {"at", "over"}, 1.5},
      {ast::Verb::Pin, "pin", {"to", "via", "over", "at", "clearance"}, 2},
      {ast::Verb::Move, "move", {"to", "via", "over", "at", "clearance"}, 2},
      {ast::Verb::Throw, "throw", {"over", "release after pass", "clearance", "at"}, 2.5},
      {ast::Verb::Release, "release", {"at", "over"}, 0},
      {ast::Verb::Settle, "settle", {}, 0},
  };
  return table;
}

const VerbSpec& verb_spec(ast::Verb v) {
  for (const auto& s : verb_specs())
    if (s.verb == v) return s;
  return verb_specs().back();
}

// ---------------------------------------------------------------- state

struct GarmentState {
  std::string name;
  std::unique_ptr<PatternInfo> pattern;
  sched::Garment setup;
  std::vector<Vec3> nominal;  // where the compiler expects each node now
  std::vector<std::vector<int>> neighbours;
  bool placed_explicitly = false;
  bool acted = false;  // an action (not the `place`) has taken it in hand
  // Placed round a ring: where each node of a free end comes to lie once
  // the dresser lets go of the ends without taking that end in hand (it
  // hangs down from the band's end, and what reaches the ground lies on
  // it, on forward), and which end it is (1: before the band, 2: after it;
  // 0: not a free end).
  std::vector<Vec3> fallen;
  std::vector<char> free_end;
  // Placed round a ring: the pattern u of the band's middle. The band runs
  // anticlockwise (seen from above) with growing u, so an end beyond it
  // winds on anticlockwise and an end before it clockwise.
  std::optional<double> band_u_mid;
  // Placed round a ring: the band's ellipse, for a wrap to lay the free
  // ends on round it. The angle is from the back (-z), as in `place`; the
  // low-u end of the band is at `angle_low` and goes on with falling angle,
  // the high-u end at `angle_high` and goes on with rising angle.
  struct RingBand {
    std::string ring;
    Vec3 centre = Vec3::Zero();  // at the top edge's height
    double rx = 0, rz = 0;
    double angle_low = 0, angle_high = 0;
    double u_low = 0, u_high = 0;  // pattern u where the band ends
    double v_top = 0;
    double opening = 0;  // angle of the opening at the front
    Vec3 lean = Vec3::Zero();  // the centre's move (x, z) for each metre below the top edge
    std::vector<sched::BandRow> fit;  // its fit to the body below the ring (empty: a straight tube)
  };
  std::optional<RingBand> ring_band;
  // Nodes a wrap laid on round the band that nothing has moved since: a
  // `tuck` of them tucks them in where they lie.
  std::vector<char> laid;
  // The last pleat was laid over cloth already on the body: a tuck after it
  // holds the pleats where they lie over it.
  bool pleats_over_cloth = false;
  Span decl_span;
};

struct Symbol {
  enum class Kind { Param, Let, Select, Material } kind;
  Value value;
  Span span;
  const SourceFile* file;
};

// A track while it is being built, with where it came from for diagnostics.
struct PendingTrack {
  sched::Track track;
  const SourceFile* file;
  Span span;
};

struct ActionContext {
  double start = 0;
  const SourceFile* file = nullptr;
  std::optional<Selection> chain_subject;     // from a `then` chain
  std::optional<Landmark> chain_landmark;     // the previous action's landmark, for `then tuck`
  std::string chain_landmark_name;
  std::optional<ast::Verb> chain_verb;        // the previous action's verb, in a `then` chain
};

struct ActionResult {
  double end = 0;
  std::optional<Selection> subject;
  std::optional<Landmark> landmark;
  std::string landmark_name;
  bool ok = true;
};

std::string verb_phrase(const SourceFile& f, Span span) {
  std::string s(f.slice(span));
  for (auto& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  if (s.size() > 72) s = s.substr(0, 69) + "...";
  return s;
}

class Compiler {
 public:
  Compiler(BodySource& bodies, PatternSource& patterns, const CompileOptions& options, Diagnostics& diags)
      : bodies_(bodies), patterns_(patterns), opt_(options), diags_(diags) {}

  std::optional<sched::Schedule> run(const ast::File& file, const SourceFile& source);

 private:
  // --- declarations
  void declare(const ast::Statement& st, const SourceFile& f);
  void load_use(const ast::UseDecl& u, Span span, const SourceFile& f);
  void setup_body(const ast::File& file, const SourceFile& f);
  void declare_garment(const ast::GarmentDecl& g, Span span, const SourceFile& f);
  void add_symbol(const std::string& name, Symbol sym, Span span, const SourceFile& f);
  void apply_overrides_check(const SourceFile& f);

  // --- expressions
  Value eval(const Expr& e, const SourceFile& f);
  Value eval_name(const ast::Name& n, Span span, const SourceFile& f);
  Value eval_call(const ast::Call& c, Span span, const SourceFile& f);
  Value eval_binary(const ast::Binary& b, Span span, const SourceFile& f);
  Value garment_part(GarmentState& g, const ast::Name& n, size_t from, Span span, const SourceFile& f);
  Value selection_query(GarmentState& g, const std::string& query, const ast::Call& c, Span span, const SourceFile& f);
  std::optional<std::map<std::string, Value>> bind_args(const ConstructorSpec& spec, const std::vector<ast::Arg>& args,
                                                        Span call_span, const SourceFile& f, bool words_ok);
  bool expect_kind(const Value& v, Value::Kind k, const std::string& what, const SourceFile& f);
  std::optional<double> expect_quantity(const Value& v, Dimension d, const std::string& what, const SourceFile& f);
  std::optional<Landmark> expect_landmark(const Expr& e, const SourceFile& f, std::string* name,
                                          std::optional<Landmark::Kind> kind = std::nullopt);
  std::optional<Selection> expect_selection(const Expr& e, const SourceFile& f);
  std::optional<sched::Color> eval_color(const Expr& e, const SourceFile& f);
  std::vector<std::string> names_in_scope() const;

  // --- actions
  ActionResult action(const ast::Action& a, ActionContext ctx);
  void statement_action(const ast::Statement& st, const SourceFile& f);
  void together(const ast::Together& t, const SourceFile& f);
  void place(const ast::Action& a, const Selection& subject, const SourceFile& f);
  void expect(const ast::ExpectDecl& e, Span span, const SourceFile& f);
  // Widens a one- or two-node subject to the cloth a hand grips round it.
  void grip(const GarmentState& g, Selection* sel) const;
  std::optional<Selection> resolve_subject(const ast::Action& a, const ActionContext& ctx);
  const ast::Clause* clause(const ast::Action& a, std::string_view kw) const;
  bool check_clauses(const ast::Action& a, const SourceFile& f);
  double duration(const ast::Action& a, const SourceFile& f, double fallback);
  double start_time(const ast::Action& a, const SourceFile& f, double fallback);
  sched::Track& add_track(sched::Track t, const SourceFile& f, Span span);
  void end_holds(const std::vector<int>& nodes, const std::string& garment, double t, const SourceFile& f, Span span,
                 bool include_tucks);
  Vec3 centre(const Selection& s) const;
  // Where a tuck of cloth coming from `from` goes in, for one aimed at `to`
  // (`thick` out from the body, which has the normal `normal` there) at
  // time `start`: beside the tucks of the same garment still held within
  // kTuckBeside of it, or `to` itself.
  Vec3 beside_held_tucks(const std::string& garment, Vec3 to, const Vec3& from, const Vec3& normal, double thick,
                         double start) const;
  // The turn of a thrown grip (see `throw`), or nullopt where it is undefined.
  std::optional<Eigen::Matrix3d> turn_of_throw(const GarmentState& g, const Selection& subject, const Vec3& from,
                                               const Vec3& to, const Vec3& over) const;
  GarmentState* garment(const std::string& name);
  void set_nominal(const Selection& s, const std::vector<Vec3>& pos);
  // How much cloth lies in the pattern between a selection's centre and the
  // nearest node still held at `start` by something the action keeps.
  double free_cloth(const GarmentState& g, const Selection& subject, double start);
  // `wrap` of a free end of a garment placed round the same ring: lays the
  // end on round the band (sched::Lay). False when it does not apply.
  bool lay_wrap(const ast::Action& a, const Selection& subject, GarmentState& g, const std::string& ring_name,
                double turns, double start, double dur, const SourceFile& f, ActionResult* res);
  sched::SourceRef ref(const SourceFile& f, Span span) const;
  // Whether the script goes on to wrap `garment` round `ring` and tuck the
  // end in (`wrap ... around RING ... then tuck`): what holds a band drawn
  // in to the body there (place() fits it only then). (The Kshatriya's
  // knots tucked in at `waist.front` do not: drawn in, its front came open
  // at 5.4 and 6 cm, though it passed on the real bodies; docs/language.md.)
  bool wrapped_and_tucked(const std::string& garment, const std::string& ring) const;

  const ast::File* file_ = nullptr;  // the script being compiled (run())
  BodySource& bodies_;
  PatternSource& patterns_;
  const CompileOptions& opt_;
  Diagnostics& diags_;
  const BodyInfo* body_ = nullptr;
  BodySpec body_spec_;
  std::map<std::string, Symbol> symbols_;
  std::vector<std::unique_ptr<GarmentState>> garments_;
  std::vector<PendingTrack> tracks_;
  std::vector<sched::Phase> phases_;
  std::vector<sched::Expectation> expectations_;
  std::optional<Selection> hand_;  // what the hands hold: the subject of a verb with no subject
  std::optional<Selection> acting_subject_;  // the subject of the action being compiled
  // The hold a `place` sets up, per garment: index into tracks_, and whether
  // it lets go once the first action has the garment in hand (a flat start)
  // or stays like a waistband (a start round a ring).
  // Per garment, the tracks of its starting position that let go when the
  // first action takes the garment in hand.
  std::map<std::string, std::vector<size_t>> first_action_holds_;
  double clock_ = 0;
  bool any_action_ = false;
  std::set<std::string> used_overrides_;
  std::set<std::string> loaded_uses_;
  int use_depth_ = 0;
  // `use NAME with P = V`: the values set for the file being brought in,
  // evaluated where the `use` is written.
  struct UseValue {
    Value value;
    const ast::UseSetting* setting;
    const SourceFile* file;
    bool matched = false;
  };
  std::map<std::string, UseValue>* use_values_ = nullptr;
  bool materials_loaded_ = false;
  sched::Schedule out_;
};

// ------------------------------------------------------------------ helpers

sched::SourceRef Compiler::ref(const SourceFile& f, Span span) const {
  LineCol lc = f.line_col(span.begin);
  return {f.path(), static_cast<int>(lc.line), static_cast<int>(lc.column), verb_phrase(f, span)};
}

GarmentState* Compiler::garment(const std::string& name) {
  for (auto& g : garments_)
    if (g->name == name) return g.get();
  return nullptr;
}

// The widest grip a throw turns over (m): two hands apart.
constexpr double kMaxTurnedGrip = 0.5;
// The widest grip a lift gathers into the hand (m); a wider one (a whole hem)
// is raised as it lies.
constexpr double kMaxGatheredLift = 0.5;
// Cloth the compiler expects this near the body lies on it (m).
constexpr double kOnTheBody = 0.08;
// How far under a ring a hem lifted to it ends (m).
constexpr double kHemBelowRing = 0.04;

// A hold: nodes kept where they are (a place, what a wrap keeps at the
// waist), as opposed to a track that moves them.
bool is_hold(const sched::Track& t) { return t.waypoints.empty() && t.end <= t.start + 1e-9 && !t.lay; }

// The largest distance between two of the points.
double spread_of(const std::vector<Vec3>& points) {
  double extent = 0;
  for (size_t a = 0; a < points.size(); ++a)
    for (size_t b = a + 1; b < points.size(); ++b) extent = std::max(extent, (points[a] - points[b]).norm());
  return extent;
}

// Where the compiler expects the garment's nodes other than these.
std::vector<Vec3> rest_of(const GarmentState& g, const std::vector<int>& nodes) {
  std::vector<char> in_set(g.nominal.size(), 0);
  for (int nd : nodes) in_set[static_cast<size_t>(nd)] = 1;
  std::vector<Vec3> rest;
  for (size_t i = 0; i < g.nominal.size(); ++i)
    if (!in_set[i]) rest.push_back(g.nominal[i]);
  return rest;
}

std::optional<Eigen::Matrix3d> Compiler::turn_of_throw(const GarmentState& g, const Selection& subject, const Vec3& from,
                                                       const Vec3& to, const Vec3& over) const {
  // The rest of the garment's centre, seen from the hand.
  std::vector<char> in_subject(g.nominal.size(), 0);
  for (int nd : subject.nodes) in_subject[static_cast<size_t>(nd)] = 1;
  Vec3 rest = Vec3::Zero();
  int count = 0;
  for (size_t i = 0; i < g.nominal.size(); ++i)
    if (!in_subject[i]) {
      rest += g.nominal[i];
      ++count;
    }
  if (count == 0) return std::nullopt;
  rest /= count;
  // A hand turns what it holds; a grip wider than two hands apart (a whole
  // edge of a toga) is carried flat.
  std::vector<Vec3> grip;
  for (int a : subject.nodes) grip.push_back(g.nominal[static_cast<size_t>(a)]);
  if (spread_of(grip) > kMaxTurnedGrip) return std::nullopt;
  // Which way the cloth faces now: the mean normal of the triangles at the
  // grip, turned away from the body's axis (an end held out beyond the arm
  // has no body surface of its own to face).
  Vec3 face = Vec3::Zero();
  for (const auto& tri : g.pattern->triangles())
    if (in_subject[static_cast<size_t>(tri[0])] || in_subject[static_cast<size_t>(tri[1])] ||
        in_subject[static_cast<size_t>(tri[2])]) {
      const Vec3& a = g.nominal[static_cast<size_t>(tri[0])];
      face += (g.nominal[static_cast<size_t>(tri[1])] - a).cross(g.nominal[static_cast<size_t>(tri[2])] - a);
    }
  Vec3 axis_point = Vec3::Zero();
  if (auto waist = body_->landmark("waist"); waist && waist->kind == Landmark::Kind::Ring) axis_point = waist->ring_center;
  Vec3 radial = from - axis_point;
  radial.y() = 0;
  if (face.norm() < 1e-12 || radial.norm() < 1e-9) return std::nullopt;
  face.normalize();
  if (face.dot(radial) < 0) face = -face;
  // A frame (towards the cloth, across, out of the body) at each end: after
  // the throw the cloth faces the way the body does where it lands.
  auto frame = [&](const Vec3& at, const Vec3& towards, std::optional<Vec3> facing) -> std::optional<Eigen::Matrix3d> {
    Vec3 out;
    body_->signed_distance(at, &out);
    if (facing) out = *facing;
    Vec3 d = towards - at;
    d -= d.dot(out) * out;
    if (d.norm() < 1e-6 || !out.allFinite()) return std::nullopt;
    d.normalize();
    Eigen::Matrix3d m;
    m.col(0) = d;
    m.col(2) = out.normalized();
    m.col(1) = m.col(2).cross(m.col(0));
    return m;
  };
  const auto f0 = frame(from, rest, face), f1 = frame(to, over, std::nullopt);
  if (!f0 || !f1) return std::nullopt;
  return Eigen::Matrix3d(*f1 * f0->transpose());
}

Vec3 Compiler::beside_held_tucks(const std::string& garment, Vec3 to, const Vec3& from, const Vec3& normal,
                                 double thick, double start) const {
  // Sideways round the body: level, across the normal.
  Vec3 across = normal.cross(Vec3::UnitY());
  if (across.norm() < 1e-6) across = Vec3::UnitX();
  across.normalize();
  // Each tuck it moves away from may put it beside another (three knots in
  // a row): a few rounds settle it.
  for (int round = 0; round < 4; ++round) {
    bool moved = false;
    for (const auto& pt : tracks_) {
      const sched::Track& held = pt.track;
      // What a `tuck` tucked in (not a waistband's hold), still held.
      if (held.kind != sched::TrackKind::Tuck || held.verb != "tuck" || held.garment != garment ||
          held.waypoints.empty() || held.release <= start)
        continue;
      const Vec3& there = held.waypoints.back();
      if ((to - there).norm() >= kTuckBeside) continue;
      // To the side its own cloth comes from, and failing that away from
      // the one already there.
      double side = (from - there).dot(across);
      if (std::abs(side) < 1e-6) side = (to - there).dot(across);
      const double sign = side < 0.0 ? -1.0 : 1.0;
      to += across * (sign * kTuckBeside - (to - there).dot(across));
      // Back onto the body, `thick` out from it.
      Vec3 n;
      const double d = body_->signed_distance(to, &n);
      if (std::isfinite(d) && n.norm() > 0.5) to += n.normalized() * (thick - d);
      moved = true;
    }
    if (!moved) break;
  }
  return to;
}

Vec3 Compiler::centre(const Selection& s) const {
  for (const auto& g : garments_) {
    if (g->name != s.garment) continue;
    Vec3 c = Vec3::Zero();
    for (int n : s.nodes) c += g->nominal[static_cast<size_t>(n)];
    return s.nodes.empty() ? c : Vec3(c / static_cast<double>(s.nodes.size()));
  }
  return Vec3::Zero();
}

void Compiler::set_nominal(const Selection& s, const std::vector<Vec3>& pos) {
  auto* g = garment(s.garment);
  if (!g) return;
  for (size_t i = 0; i < s.nodes.size() && i < pos.size(); ++i) g->nominal[static_cast<size_t>(s.nodes[i])] = pos[i];
}

std::vector<std::string> Compiler::names_in_scope() const {
  std::vector<std::string> names;
  for (const auto& [k, v] : symbols_) names.push_back(k);
  for (const auto& g : garments_) {
    names.push_back(g->name);
    for (const auto& p : g->pattern->part_names()) names.push_back(g->name + "." + p);
  }
  if (body_) {
    for (const auto& l : body_->landmark_names()) names.push_back(l);
    for (const auto& m : body_->measurement_names()) names.push_back("body." + m);
  }
  return names;
}

void Compiler::add_symbol(const std::string& name, Symbol sym, Span span, const SourceFile& f) {
  if (auto it = symbols_.find(name); it != symbols_.end()) {
    diags_.error(&f, span, "D0205", fmt::format("`{}` is already defined", name))
        .note_at(it->second.file, it->second.span, "first defined here")
        .help("give the new one a different name");
    return;
  }
  if (garment(name)) {
    diags_.error(&f, span, "D0205", fmt::format("`{}` is already a garment", name));
    return;
  }
  sym.span = span;
  sym.file = &f;
  symbols_.emplace(name, std::move(sym));
}

bool Compiler::expect_kind(const Value& v, Value::Kind k, const std::string& what, const SourceFile& f) {
  if (!v.ok()) return false;
  if (v.kind == k) return true;
  diags_.error(&f, v.span, "D0208", fmt::format("{} takes {}, found {}", what,
                                                k == Value::Kind::Selection  ? "a selection of garment nodes"
                                                : k == Value::Kind::Landmark ? "a body landmark"
                                                : k == Value::Kind::Material ? "a material"
                                                : k == Value::Kind::Color    ? "a colour"
                                                : k == Value::Kind::String   ? "a string"
                                                                             : "a value",
                                                describe_value(v)));
  return false;
}

std::optional<double> Compiler::expect_quantity(const Value& v, Dimension d, const std::string& what,
                                                const SourceFile& f) {
  if (!v.ok()) return std::nullopt;
  if (v.kind != Value::Kind::Quantity) {
    diags_.error(&f, v.span, "D0208", fmt::format("{} takes {}, found {}", what, describe(d), describe_value(v)));
    return std::nullopt;
  }
  if (!(v.quantity.dim == d)) {
    auto& diag = diags_.error(&f, v.span, "D0302",
                              fmt::format("{} takes {}, found {}", what, describe(d), describe_value(v)));
    if (d == Dimension::time()) diag.help("write a time with its unit, e.g. `over 2 s`");
    if (d == Dimension::length()) diag.help("write a length with its unit, e.g. `10 cm`");
    return std::nullopt;
  }
  return v.quantity.si;
}

// ------------------------------------------------------------------ expressions

Value Compiler::eval(const Expr& e, const SourceFile& f) {
  Value v;
  v.span = e.span;
  if (auto* n = std::get_if<ast::NumberLit>(&e.node)) {
    v.kind = Value::Kind::Quantity;
    v.quantity.si = n->value;
    if (!n->unit.empty()) {
      auto u = parse_unit(n->unit);
      if (!u) {
        std::vector<std::string> units(known_unit_atoms().begin(), known_unit_atoms().end());
        diags_.error(&f, n->unit_span.end > n->unit_span.begin ? n->unit_span : e.span, "D0303",
                     fmt::format("unknown unit `{}`", n->unit))
            .help(fmt::format("known units: {}; combine them as `g/m2` or `N*m`", list_names(units)));
        return Value{};
      }
      v.quantity.si = n->value * u->scale;
      v.quantity.dim = u->dim;
      v.quantity.unit = n->unit;
    }
    return v;
  }
  if (auto* s = std::get_if<ast::StringLit>(&e.node)) {
    v.kind = Value::Kind::String;
    v.text = s->value;
    return v;
  }
  if (auto* c = std::get_if<ast::ColorLit>(&e.node)) {
    std::string hex = c->hex.substr(1);
    if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
      diags_.error(&f, e.span, "D0213", fmt::format("`{}` is not a colour", c->hex)).help("write colours as `#rrggbb`, e.g. `#efe8d8`");
      return Value{};
    }
    v.kind = Value::Kind::Color;
    v.color = {std::stoi(hex.substr(0, 2), nullptr, 16) / 255.0, std::stoi(hex.substr(2, 2), nullptr, 16) / 255.0,
               std::stoi(hex.substr(4, 2), nullptr, 16) / 255.0};
    return v;
  }
  if (auto* n = std::get_if<ast::Name>(&e.node)) return eval_name(*n, e.span, f);
  if (auto* p = std::get_if<ast::Paren>(&e.node)) {
    Value inner = eval(*p->inner, f);
    inner.span = e.span;
    return inner;
  }
  if (auto* u = std::get_if<ast::Unary>(&e.node)) {
    Value inner = eval(*u->operand, f);
    if (!inner.ok()) return inner;
    if (inner.kind == Value::Kind::Word) {  // `-u`, `+v`: directions
      inner.text = std::string(1, u->op) + inner.text;
      inner.span = e.span;
      return inner;
    }
    if (inner.kind != Value::Kind::Quantity) {
      diags_.error(&f, e.span, "D0208", fmt::format("`{}` applies to numbers, found {}", u->op, describe_value(inner)));
      return Value{};
    }
    if (u->op == '-') inner.quantity.si = -inner.quantity.si;
    inner.span = e.span;
    return inner;
  }
  if (auto* b = std::get_if<ast::Binary>(&e.node)) return eval_binary(*b, e.span, f);
  if (auto* c = std::get_if<ast::Call>(&e.node)) return eval_call(*c, e.span, f);
  return Value{};
}

Value Compiler::eval_binary(const ast::Binary& b, Span span, const SourceFile& f) {
  Value l = eval(*b.lhs, f);
  Value r = eval(*b.rhs, f);
  if (!l.ok() || !r.ok()) return Value{};
  Value v;
  v.span = span;
  if (l.kind == Value::Kind::Selection && r.kind == Value::Kind::Selection) {
    if (l.selection.garment != r.selection.garment) {
      diags_.error(&f, span, "D0402",
                   fmt::format("cannot combine nodes of `{}` with nodes of `{}`", l.selection.garment, r.selection.garment))
          .help("a selection belongs to one garment");
      return Value{};
    }
    std::vector<int> out;
    const auto& a = l.selection.nodes;
    const auto& c = r.selection.nodes;
    switch (b.op) {
      case '+': std::set_union(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(out)); break;
      case '-': std::set_difference(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(out)); break;
      case '&': std::set_intersection(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(out)); break;
      default:
        diags_.error(&f, span, "D0208", fmt::format("selections combine with `+`, `-` or `&`, not `{}`", b.op));
        return Value{};
    }
    if (out.empty()) {
      diags_.error(&f, span, "D0401", "this selection is empty")
          .note(fmt::format("the left side has {} nodes and the right side {}", a.size(), c.size()));
      return Value{};
    }
    v.kind = Value::Kind::Selection;
    v.selection = {l.selection.garment, out};
    return v;
  }
  if (l.kind != Value::Kind::Quantity || r.kind != Value::Kind::Quantity) {
    const Value& bad = l.kind != Value::Kind::Quantity ? l : r;
    diags_.error(&f, bad.span, "D0208",
                 fmt::format("`{}` needs numbers or selections on both sides, found {}", b.op, describe_value(bad)));
    return Value{};
  }
  v.kind = Value::Kind::Quantity;
  const Quantity& a = l.quantity;
  const Quantity& c = r.quantity;
  switch (b.op) {
    case '+':
    case '-':
      if (!(a.dim == c.dim)) {
        diags_.error(&f, span, "D0301",
                     fmt::format("cannot {} {} and {}", b.op == '+' ? "add" : "subtract", describe_value(l),
                                 describe_value(r)))
            .help("both sides of `+` and `-` need the same kind of quantity");
        return Value{};
      }
      v.quantity = {b.op == '+' ? a.si + c.si : a.si - c.si, a.dim, a.unit.empty() ? c.unit : a.unit};
      return v;
    case '*':
      v.quantity = {a.si * c.si, a.dim * c.dim, ""};
      if (a.dim.dimensionless()) v.quantity.unit = c.unit;
      if (c.dim.dimensionless()) v.quantity.unit = a.unit;
      return v;
    case '/':
      if (c.si == 0) {
        diags_.error(&f, b.rhs->span, "D0305", "division by zero");
        return Value{};
      }
      v.quantity = {a.si / c.si, a.dim / c.dim, c.dim.dimensionless() ? a.unit : ""};
      return v;
    default:
      diags_.error(&f, span, "D0208", "`&` intersects selections; it does not apply to numbers");
      return Value{};
  }
}

Value Compiler::eval_name(const ast::Name& n, Span span, const SourceFile& f) {
  Value v;
  v.span = span;
  std::string full;
  for (size_t i = 0; i < n.parts.size(); ++i) full += (i ? "." : "") + n.parts[i].text;
  const std::string& first = n.parts[0].text;

  // body.<measurement>
  if (first == "body" && n.parts.size() >= 2) {
    std::string m;
    for (size_t i = 1; i < n.parts.size(); ++i) m += (i > 1 ? "." : "") + n.parts[i].text;
    if (!body_) {
      diags_.error(&f, span, "D0203", fmt::format("`{}` is not known yet: the body is not set up", full));
      return Value{};
    }
    if (auto val = body_->measurement(m)) {
      v.kind = Value::Kind::Quantity;
      v.quantity.si = *val;
      v.quantity.dim = (m.find("spread") != std::string::npos || m.find("angle") != std::string::npos ||
                        m.find("abduction") != std::string::npos)
                           ? Dimension::angle()
                           : Dimension::length();
      if (m == "leg_spread") v.quantity.dim = Dimension::length();
      v.quantity.unit = "m";
      return v;
    }
    auto names = body_->measurement_names();
    auto& d = diags_.error(&f, span, "D0203", fmt::format("the body has no measurement `{}`", m));
    if (auto s = did_you_mean(m, names); !s.empty()) d.help(s);
    d.note(fmt::format("body measurements: {}", list_names(names)));
    return Value{};
  }
  // A garment or one of its parts.
  if (auto* g = garment(first)) {
    if (n.parts.size() == 1) {
      v.kind = Value::Kind::Selection;
      v.selection.garment = g->name;
      v.selection.nodes.resize(g->pattern->node_count());
      for (size_t i = 0; i < v.selection.nodes.size(); ++i) v.selection.nodes[i] = static_cast<int>(i);
      return v;
    }
    return garment_part(*g, n, 1, span, f);
  }
  // Symbols (single names).
  if (n.parts.size() == 1) {
    if (auto it = symbols_.find(first); it != symbols_.end()) {
      Value s = it->second.value;
      s.span = span;
      return s;
    }
  }
  // Landmarks.
  if (body_) {
    if (auto lm = body_->landmark(full)) {
      v.kind = Value::Kind::Landmark;
      v.landmark = *lm;
      v.text = full;
      return v;
    }
  }
  // A plain word: directions, axes, edges, presets (the consumer decides if it fits).
  if (n.parts.size() == 1) {
    v.kind = Value::Kind::Word;
    v.text = first;
    return v;
  }
  // Unknown dotted name: most likely a landmark typo.
  auto& d = diags_.error(&f, span, "D0202", fmt::format("unknown name `{}`", full));
  auto candidates = names_in_scope();
  if (auto s = did_you_mean(full, candidates); !s.empty()) d.help(s);
  if (body_) d.note(fmt::format("the body's landmarks are {}", list_names(body_->landmark_names())));
  return Value{};
}

Value Compiler::garment_part(GarmentState& g, const ast::Name& n, size_t from, Span span, const SourceFile& f) {
  std::string part;
  for (size_t i = from; i < n.parts.size(); ++i) part += (i > from ? "." : "") + n.parts[i].text;
  Value v;
  v.span = span;
  if (auto nodes = g.pattern->part(part)) {
    if (nodes->empty()) {
      diags_.error(&f, span, "D0401", fmt::format("`{}.{}` has no nodes on this pattern", g.name, part))
          .help("use a finer `resolution` for the garment or another part");
      return Value{};
    }
    v.kind = Value::Kind::Selection;
    v.selection = {g.name, *nodes};
    return v;
  }
  auto names = g.pattern->part_names();
  auto& d = diags_.error(&f, span, "D0204", fmt::format("garment `{}` has no part `{}`", g.name, part));
  if (auto s = did_you_mean(part, names); !s.empty()) d.help(s);
  d.note(fmt::format("the {} pattern has {}", g.setup.pattern.constructor, list_names(names)));
  return Value{};
}

std::optional<std::map<std::string, Value>> Compiler::bind_args(const ConstructorSpec& spec,
                                                                const std::vector<ast::Arg>& args, Span call_span,
                                                                const SourceFile& f, bool words_ok) {
  std::map<std::string, Value> bound;
  bool ok = true;
  size_t positional = 0;
  std::vector<std::string> names;
  for (const auto& p : spec.params) names.push_back(p.name);
  for (const auto& a : args) {
    const ParamSpec* p = nullptr;
    if (a.name) {
      for (const auto& q : spec.params)
        if (q.name == a.name->text) p = &q;
      if (!p) {
        auto& d = diags_.error(&f, a.name->span, "D0206", fmt::format("`{}` takes no argument `{}`", spec.name, a.name->text));
        if (auto s = did_you_mean(a.name->text, names); !s.empty()) d.help(s);
        d.note(fmt::format("`{}` takes {}", spec.name, list_names(names)));
        ok = false;
        continue;
      }
    } else {
      if (positional >= spec.params.size()) {
        diags_.error(&f, a.span, "D0206", fmt::format("`{}` takes at most {} arguments", spec.name, spec.params.size()))
            .note(fmt::format("`{}` takes {}", spec.name, list_names(names)));
        ok = false;
        continue;
      }
      p = &spec.params[positional++];
    }
    if (bound.count(p->name)) {
      diags_.error(&f, a.span, "D0206", fmt::format("`{}` is given twice", p->name));
      ok = false;
      continue;
    }
    Value val = eval(*a.value, f);
    if (!val.ok()) {
      ok = false;
      bound[p->name] = val;  // reported already; not "missing" as well
      continue;
    }
    if (!(words_ok && val.kind != Value::Kind::Quantity)) {
      if (!expect_quantity(val, p->dim, fmt::format("`{}`", p->name), f)) {
        ok = false;
        continue;
      }
    }
    bound[p->name] = val;
  }
  for (const auto& p : spec.params) {
    if (p.required && !bound.count(p.name)) {
      diags_.error(&f, call_span, "D0207", fmt::format("`{}` needs `{}` ({})", spec.name, p.name, describe(p.dim)))
          .help(fmt::format("e.g. `{}({}: ...)`", spec.name, p.name));
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return bound;
}

namespace {

// The unit direction in the pattern plane a query word names.
std::optional<Vec2> pattern_direction(const std::string& w) {
  if (w == "right" || w == "u" || w == "+u") return Vec2(1, 0);
  if (w == "left" || w == "-u") return Vec2(-1, 0);
  if (w == "down" || w == "v" || w == "+v") return Vec2(0, 1);
  if (w == "up" || w == "-v") return Vec2(0, -1);
  return std::nullopt;
}

}  // namespace

Value Compiler::selection_query(GarmentState& g, const std::string& query, const ast::Call& c, Span span,
                                const SourceFile& f) {
  // Argument conventions: positional count first; named `from`, `toward`, `along`, `distance`, `skip`, `axis`.
  std::map<std::string, Value> named;
  std::vector<Value> positional;
  for (const auto& a : c.args) {
    Value val = eval(*a.value, f);
    if (!val.ok()) return Value{};
    if (a.name)
      named[a.name->text] = val;
    else
      positional.push_back(val);
  }
  static const std::map<std::string, std::vector<std::string>> allowed = {
      {"chain", {"from", "toward", "count"}},
      {"every", {"n", "from", "toward"}},
      {"highest", {"k", "axis"}},
      {"lowest", {"k", "axis"}},
      {"stride", {"m", "skip", "from", "toward"}},
      {"node", {"along", "from", "distance"}},
      {"near", {"u", "v"}},
  };
  auto it = allowed.find(query);
  if (it == allowed.end()) {
    std::vector<std::string> qs;
    for (const auto& [k, v] : allowed) qs.push_back(k);
    auto& d = diags_.error(&f, span, "D0403", fmt::format("garment `{}` has no query `{}`", g.name, query));
    if (auto s = did_you_mean(query, qs); !s.empty()) d.help(s);
    d.note(fmt::format("selection queries: {}", list_names(qs)));
    return Value{};
  }
  for (const auto& [k, v] : named) {
    if (std::find(it->second.begin(), it->second.end(), k) == it->second.end()) {
      for (const auto& a : c.args) {
        if (a.name && a.name->text == k) {
          auto& d = diags_.error(&f, a.name->span, "D0206", fmt::format("`{}` takes no argument `{}`", query, k));
          if (auto s = did_you_mean(k, it->second); !s.empty()) d.help(s);
          d.note(fmt::format("`{}` takes {}", query, list_names(it->second)));
        }
      }
      return Value{};
    }
  }
  auto count_arg = [&](const std::string& key, size_t pos, int fallback) -> std::optional<int> {
    const Value* val = nullptr;
    if (named.count(key)) val = &named[key];
    else if (pos < positional.size()) val = &positional[pos];
    if (!val) return fallback;
    auto q = expect_quantity(*val, Dimension::none(), fmt::format("`{}`", key), f);
    if (!q) return std::nullopt;
    if (*q < 1 || std::abs(*q - std::round(*q)) > 1e-9) {
      diags_.error(&f, val->span, "D0305", fmt::format("`{}` must be a whole number of at least 1, found {}", key,
                                                        format_quantity(val->quantity)));
      return std::nullopt;
    }
    return static_cast<int>(std::lround(*q));
  };
  const PatternInfo& pat = *g.pattern;
  auto from_node = [&]() -> std::optional<int> {
    if (!named.count("from")) {
      diags_.error(&f, span, "D0207", fmt::format("`{}` needs `from:` (the node to start at)", query))
          .help(fmt::format("e.g. `{}.{}(from: {}.corner.top_left, toward: right)`", g.name, query, g.name));
      return std::nullopt;
    }
    const Value& fv = named["from"];
    if (!expect_kind(fv, Value::Kind::Selection, "`from`", f)) return std::nullopt;
    return fv.selection.nodes.front();
  };
  auto direction = [&]() -> std::optional<Vec2> {
    if (!named.count("toward")) {
      diags_.error(&f, span, "D0207", fmt::format("`{}` needs `toward:` (right, left, up or down in the flat pattern)", query));
      return std::nullopt;
    }
    const Value& dv = named["toward"];
    auto d = dv.kind == Value::Kind::Word ? pattern_direction(dv.text) : std::nullopt;
    if (!d) {
      diags_.error(&f, dv.span, "D0403", fmt::format("`toward` takes right, left, up or down, found {}", describe_value(dv)));
      return std::nullopt;
    }
    return d;
  };
  // A chain: from a node, repeatedly step to the neighbour best aligned with the direction.
  auto chain = [&](int start, Vec2 dir) {
    std::vector<int> out{start};
    int cur = start;
    std::set<int> seen{start};
    while (true) {
      int best = -1;
      double best_score = 0.8;
      Vec2 p = pat.node_uv(static_cast<size_t>(cur));
      for (int nb : g.neighbours[static_cast<size_t>(cur)]) {
        Vec2 d = pat.node_uv(static_cast<size_t>(nb)) - p;
        double l = d.norm();
        if (l <= 0 || seen.count(nb)) continue;
        double score = d.dot(dir) / l;
        if (score > best_score) {
          best_score = score;
          best = nb;
        }
      }
      if (best < 0) break;
      out.push_back(best);
      seen.insert(best);
      cur = best;
    }
    return out;
  };
  std::vector<int> nodes;
  if (query == "chain" || query == "every" || query == "stride") {
    auto s = from_node();
    auto d = direction();
    if (!s || !d) return Value{};
    auto ch = chain(*s, *d);
    if (query == "chain") {
      auto n = count_arg("count", 99, static_cast<int>(ch.size()));
      if (!n) return Value{};
      ch.resize(std::min(ch.size(), static_cast<size_t>(*n)));
      nodes = ch;
    } else if (query == "every") {
      auto n = count_arg("n", 0, 2);
      if (!n) return Value{};
      for (size_t i = 0; i < ch.size(); i += static_cast<size_t>(*n)) nodes.push_back(ch[i]);
    } else {
      auto m = count_arg("m", 0, 1);
      if (!m) return Value{};
      int skip = 1;
      if (named.count("skip")) {
        auto q = expect_quantity(named["skip"], Dimension::none(), "`skip`", f);
        if (!q || *q < 0) return Value{};
        skip = static_cast<int>(std::lround(*q));
      }
      for (size_t i = 0; i < ch.size() && nodes.size() < static_cast<size_t>(*m); i += static_cast<size_t>(skip + 1))
        nodes.push_back(ch[i]);
    }
  } else if (query == "highest" || query == "lowest") {
    auto k = count_arg("k", 0, 1);
    if (!k) return Value{};
    int axis = 1;
    if (named.count("axis")) {
      const Value& a = named["axis"];
      if (a.kind != Value::Kind::Word || (a.text != "x" && a.text != "y" && a.text != "z")) {
        diags_.error(&f, a.span, "D0403", fmt::format("`axis` takes x, y or z, found {}", describe_value(a)));
        return Value{};
      }
      axis = a.text[0] - 'x';
    }
    std::vector<int> all(pat.node_count());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    bool hi = query == "highest";
    std::stable_sort(all.begin(), all.end(), [&](int a, int b) {
      double va = g.nominal[static_cast<size_t>(a)][axis], vb = g.nominal[static_cast<size_t>(b)][axis];
      return hi ? va > vb : va < vb;
    });
    all.resize(std::min(all.size(), static_cast<size_t>(*k)));
    nodes = all;
  } else if (query == "node") {
    // The toga paper's derived nodes: the node of an edge at a distance from a selection.
    if (!named.count("along") || !named.count("from") || !named.count("distance")) {
      diags_.error(&f, span, "D0207", "`node` needs `along:` (an edge), `from:` (a selection) and `distance:`")
          .help(fmt::format("e.g. `{}.node(along: {}.edge.straight, from: C, distance: body.shoulder_width)`", g.name, g.name));
      return Value{};
    }
    if (!expect_kind(named["along"], Value::Kind::Selection, "`along`", f) ||
        !expect_kind(named["from"], Value::Kind::Selection, "`from`", f))
      return Value{};
    auto dist = expect_quantity(named["distance"], Dimension::length(), "`distance`", f);
    if (!dist) return Value{};
    const auto& edge = named["along"].selection.nodes;
    const auto& from = named["from"].selection.nodes;
    // Where the selection meets the edge (or its node nearest to the edge).
    Vec2 origin = pat.node_uv(static_cast<size_t>(from.front()));
    double best = 1e300;
    for (int a : from)
      for (int e : edge) {
        double d = (pat.node_uv(static_cast<size_t>(a)) - pat.node_uv(static_cast<size_t>(e))).norm();
        if (d < best) {
          best = d;
          origin = pat.node_uv(static_cast<size_t>(a));
        }
      }
    int pick = -1;
    double err = 1e300;
    double longest = 0;
    for (int e : edge) {
      double d = (pat.node_uv(static_cast<size_t>(e)) - origin).norm();
      longest = std::max(longest, d);
      if (std::abs(d - *dist) < err) {
        err = std::abs(d - *dist);
        pick = e;
      }
    }
    if (pick < 0 || err > 0.1) {
      diags_.error(&f, span, "D0401",
                   fmt::format("no node of the edge lies {} from the selection", format_quantity(named["distance"].quantity)))
          .note(fmt::format("the edge reaches {:.2f} m from it", longest));
      return Value{};
    }
    nodes = {pick};
  } else if (query == "near") {
    auto u = named.count("u") ? expect_quantity(named["u"], Dimension::length(), "`u`", f) : std::optional<double>(0);
    auto vv = named.count("v") ? expect_quantity(named["v"], Dimension::length(), "`v`", f) : std::optional<double>(0);
    if (!u || !vv) return Value{};
    int pick = 0;
    double best = 1e300;
    for (size_t i = 0; i < pat.node_count(); ++i) {
      double d = (pat.node_uv(i) - Vec2(*u, *vv)).norm();
      if (d < best) {
        best = d;
        pick = static_cast<int>(i);
      }
    }
    nodes = {pick};
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  if (nodes.empty()) {
    diags_.error(&f, span, "D0401", fmt::format("`{}` selected no nodes", query));
    return Value{};
  }
  Value v;
  v.span = span;
  v.kind = Value::Kind::Selection;
  v.selection = {g.name, nodes};
  return v;
}

Value Compiler::eval_call(const ast::Call& c, Span span, const SourceFile& f) {
  const auto& parts = c.callee.parts;
  if (parts.size() >= 2) {
    if (auto* g = garment(parts[0].text)) return selection_query(*g, parts.back().text, c, span, f);
  }
  std::string name = parts[0].text;
  if (name == "fabric") {
    auto args = bind_args(fabric_constructor(), c.args, span, f, false);
    if (!args) return Value{};
    Value v;
    v.span = span;
    v.kind = Value::Kind::Material;
    auto get = [&](const std::string& k, double def) { return args->count(k) ? (*args)[k].quantity.si : def; };
    v.material.density = get("density", 0.2);
    v.material.stretch_warp = get("stretch_warp", 2e4);
    v.material.stretch_weft = get("stretch_weft", 2e4);
    v.material.shear = get("shear", 1e3);
    v.material.bending = get("bending", 1e-5);
    v.material.strain_limit = get("strain_limit", 0.05);
    v.material.friction = get("friction", 0.4);
    v.material.damping = get("damping", 0.02);
    v.material.thickness = get("thickness", 0.002);
    if (v.material.density <= 0) {
      diags_.error(&f, span, "D0305", "a fabric's `density` must be above zero");
      return Value{};
    }
    return v;
  }
  if (name == "min" || name == "max") {
    // `min(1.1 m, body.waist_height - 10 cm)`: quantities of one kind.
    if (c.args.size() < 2) {
      diags_.error(&f, span, "D0207", fmt::format("`{}` needs two or more quantities", name))
          .help(fmt::format("e.g. `{}(1.1 m, body.waist_height - 10 cm)`", name));
      return Value{};
    }
    Value best;
    for (const auto& arg : c.args) {
      if (arg.name) {
        diags_.error(&f, arg.span, "D0207", fmt::format("`{}` takes its quantities without names", name));
        return Value{};
      }
      Value v = eval(*arg.value, f);
      if (!v.ok()) return Value{};
      if (v.kind != Value::Kind::Quantity) {
        diags_.error(&f, arg.span, "D0208", fmt::format("`{}` compares quantities, found {}", name, describe_value(v)));
        return Value{};
      }
      if (best.ok() && !(best.quantity.dim == v.quantity.dim)) {
        diags_.error(&f, arg.span, "D0301",
                     fmt::format("`{}` cannot compare {} with {}", name, describe_value(best), describe_value(v)))
            .help("every quantity given to `min` or `max` must be of the same kind");
        return Value{};
      }
      if (!best.ok() || (name == "min" ? v.quantity.si < best.quantity.si : v.quantity.si > best.quantity.si)) {
        std::string unit = best.ok() ? best.quantity.unit : v.quantity.unit;
        best = v;
        if (!unit.empty()) best.quantity.unit = unit;
      }
    }
    best.span = span;
    return best;
  }
  std::vector<std::string> known{"fabric", "min", "max"};
  for (const auto& p : pattern_constructors()) known.push_back(p.name);
  auto& d = diags_.error(&f, c.callee.parts[0].span, "D0211", fmt::format("unknown function `{}`", name));
  if (auto s = did_you_mean(name, known); !s.empty()) d.help(s);
  d.note(fmt::format("known: {}", list_names(known)));
  return Value{};
}

std::optional<Landmark> Compiler::expect_landmark(const Expr& e, const SourceFile& f, std::string* name,
                                                  std::optional<Landmark::Kind> kind) {
  Value v;
  auto* n = std::get_if<ast::Name>(&e.node);
  if (n && body_) {
    std::string full;
    for (size_t i = 0; i < n->parts.size(); ++i) full += (i ? "." : "") + n->parts[i].text;
    if (!body_->landmark(full) && !garment(n->parts[0].text) && !(n->parts.size() == 1 && symbols_.count(full)) &&
        n->parts[0].text != "body") {
      auto names = body_->landmark_names();
      auto& d = diags_.error(&f, e.span, "D0202", fmt::format("the body has no landmark `{}`", full));
      if (auto s = did_you_mean(full, names); !s.empty()) d.help(s);
      d.note(fmt::format("landmarks: {}", list_names(names)));
      return std::nullopt;
    }
  }
  v = eval(e, f);
  if (!v.ok()) return std::nullopt;
  if (v.kind != Value::Kind::Landmark) {
    expect_kind(v, Value::Kind::Landmark, "this clause", f);
    return std::nullopt;
  }
  if (kind && v.landmark.kind != *kind) {
    const char* want = *kind == Landmark::Kind::Ring ? "a ring round the body (like `waist`)"
                       : *kind == Landmark::Kind::Chain ? "a limb (like `left_arm`)"
                                                        : "a point on the body";
    std::vector<std::string> fitting;
    for (const auto& l : body_->landmark_names())
      if (auto lm = body_->landmark(l); lm && lm->kind == *kind) fitting.push_back(l);
    diags_.error(&f, e.span, "D0212", fmt::format("`{}` is not {}", v.text, want))
        .note(fmt::format("these fit: {}", list_names(fitting)));
    return std::nullopt;
  }
  if (name) *name = v.text;
  return v.landmark;
}

std::optional<Selection> Compiler::expect_selection(const Expr& e, const SourceFile& f) {
  Value v = eval(e, f);
  if (!v.ok()) return std::nullopt;
  if (v.kind == Value::Kind::Word) {
    auto candidates = names_in_scope();
    auto& d = diags_.error(&f, e.span, "D0201", fmt::format("unknown name `{}`", v.text));
    if (auto s = did_you_mean(v.text, candidates); !s.empty()) d.help(s);
    else d.help("select garment nodes first, e.g. `select C = toga.line_c`");
    return std::nullopt;
  }
  if (!expect_kind(v, Value::Kind::Selection, "this action", f)) return std::nullopt;
  return v.selection;
}

std::optional<sched::Color> Compiler::eval_color(const Expr& e, const SourceFile& f) {
  Value v = eval(e, f);
  if (!v.ok()) return std::nullopt;
  if (v.kind == Value::Kind::Color) return v.color;
  if (v.kind == Value::Kind::Word) {
    if (auto it = named_colors().find(v.text); it != named_colors().end()) return it->second;
    std::vector<std::string> names;
    for (const auto& [k, c] : named_colors()) names.push_back(k);
    auto& d = diags_.error(&f, e.span, "D0213", fmt::format("unknown colour `{}`", v.text));
    if (auto s = did_you_mean(v.text, names); !s.empty()) d.help(s);
    d.note(fmt::format("named colours: {}; or write `#rrggbb`", list_names(names)));
    return std::nullopt;
  }
  expect_kind(v, Value::Kind::Color, "a colour", f);
  return std::nullopt;
}

// ------------------------------------------------------------------ declarations

void Compiler::load_use(const ast::UseDecl& u, Span span, const SourceFile& f) {
  std::string path = u.is_path ? u.target : opt_.stdlib_dir + "/" + u.target + ".drape";
  if (u.is_path && !path.empty() && path[0] != '/') {
    auto slash = f.path().find_last_of('/');
    if (slash != std::string::npos) path = f.path().substr(0, slash + 1) + path;
  }
  if (loaded_uses_.count(path)) {
    if (!u.settings.empty())
      diags_.error(&f, u.settings.front().span, "D0205",
                   fmt::format("`{}` is already brought in: its parameters are set where it is first used", u.target))
          .help("put all the settings on the first `use`");
    return;
  }
  loaded_uses_.insert(path);
  if (u.target == "materials") materials_loaded_ = true;
  std::optional<std::string> text = opt_.read_file ? opt_.read_file(path) : std::nullopt;
  if (!text) {
    diags_.error(&f, span, "D0210", fmt::format("cannot read `{}` for `use`", u.is_path ? u.target : u.target + ".drape"))
        .help(u.is_path ? "give a path relative to this file" : "`use NAME` looks for NAME.drape in the standard library");
    return;
  }
  if (use_depth_ > 8) {
    diags_.error(&f, span, "D0210", "`use` nests too deeply (a file uses itself?)");
    return;
  }
  auto src = std::make_shared<const SourceFile>(u.is_path ? u.target : "stdlib/" + u.target + ".drape", *text);
  const SourceFile* kept = diags_.keep(src);
  ast::File used = lang::Parse(*kept, diags_);
  // The values `with` sets, evaluated here, in the using file.
  std::map<std::string, UseValue> values;
  for (const auto& s : u.settings) {
    if (values.count(s.name.text)) {
      diags_.error(&f, s.name.span, "D0205", fmt::format("`{}` is set twice", s.name.text))
          .help("set each parameter once");
      continue;
    }
    Value v = eval(*s.value, f);
    if (v.ok()) values[s.name.text] = UseValue{v, &s, &f};
  }
  std::map<std::string, UseValue>* outer = use_values_;
  use_values_ = &values;
  ++use_depth_;
  for (const auto& st : used.statements) {
    // A used file brings its declarations; its actions belong to it alone
    // unless it is a base style being varied.
    declare(st, *kept);
    if (std::holds_alternative<ast::Action>(st.node) || std::holds_alternative<ast::Together>(st.node))
      statement_action(st, *kept);
    if (auto* e = std::get_if<ast::ExpectDecl>(&st.node)) expect(*e, st.span, *kept);
  }
  --use_depth_;
  use_values_ = outer;
  // Settings that named no parameter of the file.
  std::vector<std::string> params;
  for (const auto& st : used.statements)
    if (auto* p = std::get_if<ast::ParamDecl>(&st.node)) params.push_back(p->name.text);
  for (const auto& [name, uv] : values) {
    if (uv.matched || std::find(params.begin(), params.end(), name) != params.end()) continue;
    auto& d = diags_.error(&f, uv.setting->name.span, "D0209",
                           fmt::format("`{}` has no parameter `{}`", u.target, name));
    if (auto s = did_you_mean(name, params); !s.empty()) d.help(s);
    d.note(params.empty() ? fmt::format("`{}` declares no parameters", u.target)
                          : fmt::format("its parameters are {}", list_names(params)));
  }
}

void Compiler::setup_body(const ast::File& file, const SourceFile& f) {
  body_spec_ = opt_.default_body;
  for (const auto& st : file.statements) {
    auto* b = std::get_if<ast::BodyDecl>(&st.node);
    if (!b) continue;
    auto* call = std::get_if<ast::Call>(&b->value->node);
    const ast::Name* word = std::get_if<ast::Name>(&b->value->node);
    std::string kind = call ? call->callee.parts[0].text : word ? word->parts[0].text : "";
    const ConstructorSpec* spec = nullptr;
    for (const auto& c : body_constructors())
      if (c.name == kind) spec = &c;
    if (!spec) {
      std::vector<std::string> known;
      for (const auto& c : body_constructors()) known.push_back(c.name);
      auto& d = diags_.error(&f, b->value->span, "D0211", fmt::format("unknown body `{}`", kind));
      if (auto s = did_you_mean(kind, known); !s.empty()) d.help(s);
      d.note(fmt::format("bodies: {}, e.g. `body preset(slim)` or `body sphere(radius: 0.4 m)`", list_names(known)));
      continue;
    }
    BodySpec bs;
    bs.kind = kind == "preset" || kind == "file" ? kind : kind;
    if (kind == "preset" || kind == "file") {
      bs.name = kind == "preset" ? "default" : "";
      if (call) {
        for (const auto& a : call->args) {
          if (!a.name) {
            if (auto* w = std::get_if<ast::Name>(&a.value->node)) bs.name = w->parts[0].text;
            else if (auto* s = std::get_if<ast::StringLit>(&a.value->node)) bs.name = s->value;
            continue;
          }
          Value v = eval(*a.value, f);
          if (auto q = expect_quantity(v, v.kind == Value::Kind::Quantity ? v.quantity.dim : Dimension::length(),
                                       fmt::format("`{}`", a.name->text), f))
            bs.params[a.name->text] = *q;
        }
      }
      if (kind == "file" && !bs.name.empty() && bs.name[0] != '/') {
        auto slash = f.path().find_last_of('/');
        if (slash != std::string::npos) bs.name = f.path().substr(0, slash + 1) + bs.name;
      }
    } else {
      bs.name = kind;
      if (call) {
        auto args = bind_args(*spec, call->args, b->value->span, f, false);
        if (!args) continue;
        for (const auto& [k, v] : *args) bs.params[k] = v.quantity.si;
      }
    }
    body_spec_ = bs;
    break;
  }
  // `--set body.NAME=VALUE` adjusts the body's measurements.
  for (const auto& o : opt_.overrides) {
    if (o.name.rfind("body.", 0) != 0) continue;
    used_overrides_.insert(o.name);
    auto src = std::make_shared<const SourceFile>("--set " + o.name, "param x = " + o.value + "\n");
    const SourceFile* kept = diags_.keep(src);
    ast::File parsed = lang::Parse(*kept, diags_);
    if (parsed.statements.empty()) continue;
    auto* p = std::get_if<ast::ParamDecl>(&parsed.statements[0].node);
    if (!p) continue;
    Value v = eval(*p->default_value, *kept);
    if (v.ok() && v.kind == Value::Kind::Quantity) body_spec_.params[o.name.substr(5)] = v.quantity.si;
  }
  std::string error;
  body_ = bodies_.get(body_spec_, &error);
  if (!body_) {
    diags_.error(&f, Span{0, 0}, "D0601", fmt::format("cannot set up the body: {}", error));
  }
}

void Compiler::declare_garment(const ast::GarmentDecl& g, Span span, const SourceFile& f) {
  if (garment(g.name.text) || symbols_.count(g.name.text)) {
    diags_.error(&f, g.name.span, "D0205", fmt::format("`{}` is already defined", g.name.text));
    return;
  }
  auto* call = std::get_if<ast::Call>(&g.pattern->node);
  if (!call) {
    diags_.error(&f, g.pattern->span, "D0211", "a garment is made from a pattern, e.g. `rectangle(2 m, 1.15 m)`");
    return;
  }
  const ConstructorSpec* spec = nullptr;
  for (const auto& c : pattern_constructors())
    if (c.name == call->callee.parts[0].text) spec = &c;
  if (!spec) {
    std::vector<std::string> known;
    for (const auto& c : pattern_constructors()) known.push_back(c.name);
    auto& d = diags_.error(&f, call->callee.parts[0].span, "D0211",
                           fmt::format("unknown pattern `{}`", call->callee.parts[0].text));
    if (auto s = did_you_mean(call->callee.parts[0].text, known); !s.empty()) d.help(s);
    d.note(fmt::format("patterns: {}", list_names(known)));
    return;
  }
  auto args = bind_args(*spec, call->args, g.pattern->span, f, false);
  if (!args) return;
  PatternSpec ps;
  ps.constructor = spec->name;
  for (const auto& p : spec->params) {
    // Only what the script says: the pattern constructor owns its defaults.
    if (args->count(p.name)) ps.args[p.name] = (*args)[p.name].quantity.si;
  }
  // A pattern's resolution, as an argument or a property: finer than 3 mm
  // is millions of nodes, coarser than 50 cm no cloth at all.
  auto resolution_ok = [&](const Quantity& q, Span at) {
    if (q.si >= 0.003 - 1e-12 && q.si <= 0.5 + 1e-12) return true;
    diags_.error(&f, at, "D0305", fmt::format("`resolution` must be between 3 mm and 50 cm, found {}", format_quantity(q)))
        .help("the edge length of the cloth's mesh: 2 cm shows folds, 5 cm runs fast");
    return false;
  };
  for (const auto& [k, v] : ps.args) {
    if (v < 0 || ((k == "width" || k == "height" || k == "diameter" || k == "resolution") && v <= 0)) {
      diags_.error(&f, g.pattern->span, "D0305", fmt::format("`{}` must be above zero", k));
      return;
    }
    if (k == "resolution" && !resolution_ok((*args)[k].quantity, g.pattern->span)) return;
  }
  auto state = std::make_unique<GarmentState>();
  state->name = g.name.text;
  state->decl_span = span;
  state->setup.name = g.name.text;
  // Properties.
  static const std::vector<std::string> props{"material", "color", "colour", "band", "resolution"};
  for (const auto& p : g.props) {
    const std::string& key = p.key.text;
    if (key == "material") {
      Value v = eval(*p.value, f);
      // A standard material named before `use materials`: bring them in.
      if (v.kind == Value::Kind::Word && !materials_loaded_ && opt_.read_file && !opt_.stdlib_dir.empty() &&
          opt_.read_file(opt_.stdlib_dir + "/materials.drape")) {
        ast::UseDecl u;
        u.target = "materials";
        load_use(u, p.value->span, f);
        v = eval(*p.value, f);
      }
      if (v.kind == Value::Kind::Word) {
        std::vector<std::string> mats;
        for (const auto& [k, s] : symbols_)
          if (s.kind == Symbol::Kind::Material) mats.push_back(k);
        auto& d = diags_.error(&f, p.value->span, "D0201", fmt::format("unknown material `{}`", v.text));
        if (auto s = did_you_mean(v.text, mats); !s.empty()) d.help(s);
        d.note(fmt::format("materials: {}", list_names(mats)));
      } else if (expect_kind(v, Value::Kind::Material, "`material`", f)) {
        state->setup.material = v.material;
      }
    } else if (key == "color" || key == "colour") {
      if (auto c = eval_color(*p.value, f)) state->setup.color = *c;
    } else if (key == "resolution") {
      Value v = eval(*p.value, f);
      if (auto q = expect_quantity(v, Dimension::length(), "`resolution`", f)) {
        if (resolution_ok(v.quantity, p.value->span)) ps.args["resolution"] = *q;
      }
    } else if (key == "band") {
      // band NAME(edge: straight|top|bottom|left|right, width: L, color: C)
      auto* bc = std::get_if<ast::Call>(&p.value->node);
      if (!bc) {
        diags_.error(&f, p.value->span, "D0208", "a band is written `band NAME(edge: top, width: 7 cm, color: purple)`");
        continue;
      }
      sched::Band band;
      band.name = bc->callee.parts[0].text;
      std::string edge = "top";
      double width = 0.05;
      for (const auto& a : bc->args) {
        if (!a.name) continue;
        if (a.name->text == "edge") {
          Value v = eval(*a.value, f);
          if (v.kind == Value::Kind::Word) edge = v.text;
        } else if (a.name->text == "width") {
          if (auto q = expect_quantity(eval(*a.value, f), Dimension::length(), "`width`", f)) width = *q;
        } else if (a.name->text == "color" || a.name->text == "colour") {
          if (auto c = eval_color(*a.value, f)) band.color = *c;
        } else {
          diags_.error(&f, a.name->span, "D0206", fmt::format("a band takes no `{}`", a.name->text))
              .note("a band takes `edge`, `width`, `color`");
        }
      }
      double W = ps.args.count("width") ? ps.args["width"] : ps.args.count("diameter") ? ps.args["diameter"] : 1e3;
      double H = ps.args.count("height") ? ps.args["height"] : 1e3;
      if (edge == "top" || edge == "straight") band.v_max = width;
      else if (edge == "bottom") band.v_min = H - width;
      else if (edge == "left") band.u_max = width;
      else if (edge == "right") band.u_min = W - width;
      else {
        diags_.error(&f, p.value->span, "D0403", fmt::format("a band's `edge` is top, bottom, left, right or straight, found `{}`", edge));
        continue;
      }
      state->setup.bands.push_back(band);
    } else {
      auto& d = diags_.error(&f, p.key.span, "D0206", fmt::format("a garment has no property `{}`", key));
      if (auto s = did_you_mean(key, props); !s.empty()) d.help(s);
      d.note("garment properties: `material`, `color`, `band`, `resolution`");
    }
  }
  // A draft is meshed no finer than the options say: a run's time goes
  // with the number of nodes, and a preview does without the finest folds.
  if (opt_.finest_edge > 0) {
    double asked = 0;
    for (const auto& p : spec->params)
      if (p.name == "resolution") asked = ps.args.count("resolution") ? ps.args["resolution"] : p.default_si;
    if (asked > 0 && asked < opt_.finest_edge) ps.args["resolution"] = opt_.finest_edge;
  }
  std::string error;
  state->pattern = patterns_.make(ps, &error);
  if (!state->pattern) {
    diags_.error(&f, g.pattern->span, "D0602", fmt::format("cannot make the pattern: {}", error));
    return;
  }
  state->setup.pattern = ps;
  size_t n = state->pattern->node_count();
  state->neighbours.assign(n, {});
  for (const auto& t : state->pattern->triangles()) {
    for (int i = 0; i < 3; ++i) {
      int a = t[static_cast<size_t>(i)], b = t[static_cast<size_t>((i + 1) % 3)];
      state->neighbours[static_cast<size_t>(a)].push_back(b);
      state->neighbours[static_cast<size_t>(b)].push_back(a);
    }
  }
  for (auto& nb : state->neighbours) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
  // Default placement: flat and level, its centre 30 cm above the body's top.
  double top = 2.0;
  if (body_) {
    if (auto h = body_->measurement("height")) top = *h;
    else if (auto lm = body_->landmark("top")) top = lm->point.y();
  }
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(state->pattern->node_uv(i));
    hi = hi.cwiseMax(state->pattern->node_uv(i));
  }
  Vec2 mid = (lo + hi) / 2;
  state->nominal.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Vec2 uv = state->pattern->node_uv(i) - mid;
    state->nominal[i] = Vec3(uv.x(), top + 0.3, uv.y());
  }
  state->setup.placement = "flat, level, above the body";
  state->setup.initial_positions = state->nominal;
  garments_.push_back(std::move(state));
}

void Compiler::declare(const ast::Statement& st, const SourceFile& f) {
  if (auto* s = std::get_if<ast::StyleDecl>(&st.node)) {
    if (use_depth_ == 0) {
      out_.style = s->name.text;
      out_.title = s->title ? s->title->value : "";
    }
  } else if (auto* p = std::get_if<ast::ParamDecl>(&st.node)) {
    Value v = eval(*p->default_value, f);
    if (!v.ok()) return;
    // `use FILE with NAME = VALUE` replaces the default of FILE's parameter.
    if (use_values_) {
      if (auto it = use_values_->find(p->name.text); it != use_values_->end()) {
        UseValue& uv = it->second;
        uv.matched = true;
        const Value& sv = uv.value;
        if (sv.kind != v.kind || (v.kind == Value::Kind::Quantity && !(sv.quantity.dim == v.quantity.dim))) {
          diags_.error(uv.file, uv.setting->value->span, "D0304",
                       fmt::format("`{}` is set to {}, but it is {}", p->name.text, describe_value(sv), describe_value(v)))
              .note_at(&f, p->default_value->span, "the parameter is declared here");
        } else {
          Value set = sv;
          set.span = v.span;
          v = set;
        }
      }
    }
    // `--set NAME=VALUE` replaces the default, checked like source.
    for (const auto& o : opt_.overrides) {
      if (o.name != p->name.text) continue;
      used_overrides_.insert(o.name);
      auto src = std::make_shared<const SourceFile>("--set " + o.name, "param x = " + o.value + "\n");
      const SourceFile* kept = diags_.keep(src);
      ast::File parsed = lang::Parse(*kept, diags_);
      if (parsed.statements.empty()) break;
      auto* op = std::get_if<ast::ParamDecl>(&parsed.statements[0].node);
      if (!op) break;
      Value ov = eval(*op->default_value, *kept);
      if (!ov.ok()) break;
      if (ov.kind != v.kind || (v.kind == Value::Kind::Quantity && !(ov.quantity.dim == v.quantity.dim))) {
        diags_.error(kept, op->default_value->span, "D0304",
                     fmt::format("`--set {}` gives {}, but `{}` is {}", o.name, describe_value(ov), o.name,
                                 describe_value(v)))
            .note_at(&f, p->default_value->span, "the parameter is declared here");
        break;
      }
      ov.span = v.span;
      v = ov;
    }
    add_symbol(p->name.text, {Symbol::Kind::Param, v, {}, nullptr}, p->name.span, f);
  } else if (auto* l = std::get_if<ast::LetDecl>(&st.node)) {
    Value v = eval(*l->value, f);
    if (v.ok()) add_symbol(l->name.text, {Symbol::Kind::Let, v, {}, nullptr}, l->name.span, f);
  } else if (auto* u = std::get_if<ast::UseDecl>(&st.node)) {
    load_use(*u, st.span, f);
  } else if (auto* m = std::get_if<ast::MaterialDecl>(&st.node)) {
    Value v = eval(*m->value, f);
    if (!v.ok()) return;
    if (!expect_kind(v, Value::Kind::Material, "`material`", f)) return;
    v.material.name = m->name.text;
    add_symbol(m->name.text, {Symbol::Kind::Material, v, {}, nullptr}, m->name.span, f);
  } else if (auto* g = std::get_if<ast::GarmentDecl>(&st.node)) {
    declare_garment(*g, st.span, f);
  } else if (auto* s2 = std::get_if<ast::SelectDecl>(&st.node)) {
    auto sel = expect_selection(*s2->value, f);
    if (!sel) return;
    Value v;
    v.kind = Value::Kind::Selection;
    v.selection = *sel;
    add_symbol(s2->name.text, {Symbol::Kind::Select, v, {}, nullptr}, s2->name.span, f);
  }
}

// ------------------------------------------------------------------ actions

const ast::Clause* Compiler::clause(const ast::Action& a, std::string_view kw) const {
  for (const auto& c : a.clauses)
    if (c.keyword.text == kw) return &c;
  return nullptr;
}

bool Compiler::check_clauses(const ast::Action& a, const SourceFile& f) {
  const VerbSpec& spec = verb_spec(a.verb);
  bool ok = true;
  std::set<std::string> seen;
  for (const auto& c : a.clauses) {
    const std::string& kw = c.keyword.text;
    bool allowed = std::find(spec.clauses.begin(), spec.clauses.end(), kw) != spec.clauses.end();
    // `over` is a duration for every verb that moves something.
    if (kw == "over" && a.verb != ast::Verb::Settle && a.verb != ast::Verb::Place) allowed = true;
    if (!allowed) {
      diags_.error(&f, c.keyword.span, "D0502", fmt::format("`{}` takes no `{}`", spec.name, kw))
          .note(spec.clauses.empty() ? fmt::format("`{}` takes no clauses", spec.name)
                                     : fmt::format("`{}` takes {}", spec.name, list_names(spec.clauses)));
      ok = false;
    }
    // `over` may appear twice on throw (landmark and duration); others once.
    if (seen.count(kw) && !(kw == "over" && a.verb == ast::Verb::Throw)) {
      diags_.error(&f, c.keyword.span, "D0502", fmt::format("`{}` is given twice", kw));
      ok = false;
    }
    seen.insert(kw);
  }
  auto need = [&](std::initializer_list<const char*> any, const char* example) {
    for (const char* k : any)
      if (clause(a, k)) return;
    diags_.error(&f, a.verb_ident.span, "D0503", fmt::format("`{}` needs `{}`", spec.name, *any.begin()))
        .help(fmt::format("e.g. `{}`", example));
    ok = false;
  };
  switch (a.verb) {
    case ast::Verb::Place: need({"around", "at"}, "place lungi around waist"); break;
    case ast::Verb::Fold: need({"every"}, "fold C every 2 over 2 s"); break;
    case ast::Verb::Slide: need({"along"}, "slide C along left_arm to shoulder.left"); break;
    case ast::Verb::Wrap:
      need({"around"}, "wrap sari.end.left around waist turns 3");
      // Chained to a tuck, a wrap may go on until the end is reached.
      if (!(a.then && a.then->verb == ast::Verb::Tuck)) need({"turns"}, "wrap sari.end.left around waist turns 3");
      break;
    case ast::Verb::Pass:
      need({"between legs"}, "pass dhoti.end.left between legs to waist.back");
      need({"to"}, "pass dhoti.end.left between legs to waist.back");
      break;
    case ast::Verb::Lift: need({"to", "by"}, "lift lungi.edge.bottom to waist.front"); break;
    case ast::Verb::Pin: need({"to"}, "pin P_S to shoulder.right"); break;
    case ast::Verb::Move: need({"to"}, "move toga.corner.far to hip.right"); break;
    case ast::Verb::Throw: need({"over"}, "throw toga.end.far over shoulder.left release after pass"); break;
    default: break;
  }
  return ok;
}

double Compiler::duration(const ast::Action& a, const SourceFile& f, double fallback) {
  for (const auto& c : a.clauses) {
    if (c.keyword.text != "over" || !c.value) continue;
    // `throw X over LANDMARK`: that `over` is the landmark, not the duration.
    if (auto* n = std::get_if<ast::Name>(&c.value->node); n && a.verb == ast::Verb::Throw && body_) {
      std::string full;
      for (size_t i = 0; i < n->parts.size(); ++i) full += (i ? "." : "") + n->parts[i].text;
      if (body_->landmark(full) || (n->parts.size() > 1 && n->parts[0].text != "body")) continue;
    }
    Value v = eval(*c.value, f);
    if (auto q = expect_quantity(v, Dimension::time(), "`over`", f)) {
      if (*q <= 0) {
        diags_.error(&f, c.value->span, "D0305", fmt::format("`over` needs a time above zero, found {}", format_quantity(v.quantity)));
        return fallback;
      }
      return *q;
    }
    return fallback;
  }
  return fallback;
}

double Compiler::start_time(const ast::Action& a, const SourceFile& f, double fallback) {
  const ast::Clause* c = clause(a, "at");
  if (!c || !c->value) return fallback;
  // `at LANDMARK` (tuck, pleat, place) is a place, not a time.
  Value v = eval(*c->value, f);
  if (v.kind == Value::Kind::Landmark || v.kind == Value::Kind::Error) return fallback;
  if (auto q = expect_quantity(v, Dimension::time(), "`at`", f)) {
    if (*q < 0) {
      diags_.error(&f, c->value->span, "D0305", "`at` needs a time of zero or more");
      return fallback;
    }
    return *q;
  }
  return fallback;
}

void Compiler::end_holds(const std::vector<int>& nodes, const std::string& gname, double t, const SourceFile& f,
                         Span span, bool include_tucks) {
  std::set<int> set(nodes.begin(), nodes.end());
  for (auto& pt : tracks_) {
    auto& tr = pt.track;
    if (tr.garment != gname) continue;
    bool shares = std::any_of(tr.nodes.begin(), tr.nodes.end(), [&](int n) { return set.count(n) > 0; });
    if (!shares) continue;
    // A hold (a place, what a wrap keeps at the waist) does not move, so it
    // can give up just the nodes taken over.
    if (is_hold(tr) && tr.release > t) {
      std::vector<int> keep;
      for (int n : tr.nodes)
        if (!set.count(n)) keep.push_back(n);
      if (!keep.empty()) {
        tr.nodes = keep;
        continue;
      }
    }
    if (tr.start < t + 1e-9 && tr.end > t + 1e-9) {
      diags_.error(&f, span, "D0501",
                   fmt::format("these nodes are still being moved by `{}` until {:.2f} s", tr.verb, tr.end))
          .note_at(pt.file, pt.span, "the other action is here")
          .help("run the actions one after the other, or `settle` in between");
      continue;
    }
    if (tr.kind == sched::TrackKind::Tuck && !include_tucks) continue;
    if (tr.release > t && tr.end <= t + 1e-9) {
      tr.release = t;
      tr.release_fade = 0;  // the new track takes over at once
    }
  }
}

sched::Track& Compiler::add_track(sched::Track t, const SourceFile& f, Span span) {
  t.source = ref(f, span);
  end_holds(t.nodes, t.garment, t.start, f, span, true);
  if (auto it = first_action_holds_.find(t.garment); it != first_action_holds_.end() && t.verb != "place") {
    // A flat start, and the free ends of a start round a ring, are held
    // until the first action takes the garment in hand.
    for (size_t idx : it->second) {
    auto& hold = tracks_[idx].track;
    if (std::isinf(hold.release)) {
      // Let go as the first action takes the garment in hand: holding the
      // rest still while the hands pull would only stretch the cloth.
      hold.release = t.start;
      hold.release_fade = 0.3;
      // A free end this action does not take falls: the plan has it where
      // it comes to lie, so that the action that takes it later starts
      // from there, not from where the dresser held it out.
      if (GarmentState* g = garment(t.garment); g && !g->acted && g->free_end.size() == g->nominal.size()) {
        // Taken: by any node of this track, or of the action's subject (a
        // wrap's first track may lay only rows of the band).
        bool taken[3] = {false, false, false};
        for (int nd : t.nodes) taken[static_cast<size_t>(g->free_end[static_cast<size_t>(nd)])] = true;
        if (acting_subject_ && acting_subject_->garment == t.garment)
          for (int nd : acting_subject_->nodes) taken[static_cast<size_t>(g->free_end[static_cast<size_t>(nd)])] = true;
        for (size_t i = 0; i < g->nominal.size(); ++i)
          if (g->free_end[i] != 0 && !taken[static_cast<size_t>(g->free_end[i])]) g->nominal[i] = g->fallen[i];
      }
    }
    }
  }
  if (t.verb != "place")
    if (GarmentState* g = garment(t.garment)) g->acted = true;
  if (!is_hold(t) && !t.lay) {
    // Moved again: no longer lying where a wrap laid it.
    if (GarmentState* g = garment(t.garment); g && !g->laid.empty())
      for (int n : t.nodes) g->laid[static_cast<size_t>(n)] = 0;
  }
  tracks_.push_back({std::move(t), &f, span});
  return tracks_.back().track;
}

void Compiler::grip(const GarmentState& g, Selection* sel) const {
  // A hand holding a corner or a single node grips the cloth round it, not
  // one point: one node pulling a whole cloth would stretch the edges at it
  // far past what woven cloth allows.
  constexpr double kGripRadius = 0.05;  // m, in the flat pattern: a fist
  if (sel->nodes.empty() || sel->nodes.size() > 2) return;
  std::vector<Vec2> held;
  for (int nd : sel->nodes) held.push_back(g.pattern->node_uv(static_cast<size_t>(nd)));
  std::vector<int> out;
  for (size_t i = 0; i < g.pattern->node_count(); ++i) {
    const Vec2 uv = g.pattern->node_uv(i);
    for (const Vec2& h : held)
      if ((uv - h).norm() <= kGripRadius) {
        out.push_back(static_cast<int>(i));
        break;
      }
  }
  sel->nodes = std::move(out);
}

std::optional<Selection> Compiler::resolve_subject(const ast::Action& a, const ActionContext& ctx) {
  if (a.subject) return expect_selection(*a.subject, *ctx.file);
  if (ctx.chain_subject) return ctx.chain_subject;
  if (hand_) return hand_;
  // Hands empty: take the garment's free end, the named end farthest from
  // everything held.
  if (garments_.empty()) {
    diags_.error(ctx.file, a.verb_ident.span, "D0504", fmt::format("`{}` has nothing to act on: there is no garment yet", a.verb_ident.text))
        .help("declare one first, e.g. `garment scarf = rectangle(1.6 m, 30 cm)`");
    return std::nullopt;
  }
  GarmentState& g = *garments_.front();
  std::vector<int> held;
  for (const auto& pt : tracks_)
    if (pt.track.garment == g.name && pt.track.release > ctx.start) held.insert(held.end(), pt.track.nodes.begin(), pt.track.nodes.end());
  std::optional<Selection> best;
  double best_d = -1;
  for (const auto& name : g.pattern->part_names()) {
    if (name.rfind("end.", 0) != 0) continue;
    auto nodes = g.pattern->part(name);
    if (!nodes || nodes->empty()) continue;
    double d = 1e9;
    for (int h : held)
      for (int n : *nodes) d = std::min(d, (g.pattern->node_uv(static_cast<size_t>(h)) - g.pattern->node_uv(static_cast<size_t>(n))).norm());
    if (d > best_d) {
      best_d = d;
      best = Selection{g.name, *nodes};
    }
  }
  if (!best) {
    diags_.error(ctx.file, a.verb_ident.span, "D0504", fmt::format("`{}` needs to be told what to act on", a.verb_ident.text))
        .help(fmt::format("name the nodes, e.g. `{} {}.edge.top ...`", a.verb_ident.text, g.name));
  }
  return best;
}

namespace {

// Unit normal of the garment's nominal surface near a node (for folds).
Vec3 surface_normal(const PatternInfo& pat, const std::vector<Vec3>& pos, int node) {
  Vec3 n = Vec3::Zero();
  for (const auto& t : pat.triangles()) {
    if (t[0] != node && t[1] != node && t[2] != node) continue;
    const Vec3& a = pos[static_cast<size_t>(t[0])];
    const Vec3& b = pos[static_cast<size_t>(t[1])];
    const Vec3& c = pos[static_cast<size_t>(t[2])];
    n += (b - a).cross(c - a);
  }
  return n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitY();
}

// Time at which an eased track has covered `fraction` of its path.
double time_at_fraction(double start, double end, double fraction) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 40; ++i) {
    double mid = (lo + hi) / 2;
    double e = mid * mid * mid * (mid * (mid * 6 - 15) + 10);
    (e < fraction ? lo : hi) = mid;
  }
  return start + (end - start) * hi;
}

// A band `depth` deep hung from `ring` as a straight tube of half-axes
// (rx, rz) (wide enough for every ring it hangs past, clearance included),
// fitted to the body: each row is drawn in (the tube's ellipse scaled about
// the ring's centre, leaning with `lean`) as far as it stays half the
// clearance out of the body, as a dresser draws a wrap in at the waist,
// where it is gathered, and lets it fall straight from the hips down.
// No row is narrower than one above it, the cloth slopes in by at most
// kMaxFitSlope, and no row is drawn in to less than kLeastFit of the tube.
// Empty where the tube needs no fitting (it is drawn in by under 1 %).
std::vector<sched::BandRow> fit_band_to_body(const BodyInfo& body, const Landmark& ring, double rx, double rz,
                                             const Vec3& lean, double depth, double clearance) {
  constexpr double kRowStep = 0.02, kScaleStep = 0.01, kLeastFit = 0.55, kMaxFitSlope = 0.6;
  const int rows = std::max(1, static_cast<int>(std::ceil(depth / kRowStep)));
  const double mean_r = 0.5 * (rx + rz);
  std::vector<sched::BandRow> fit(static_cast<size_t>(rows) + 1);
  for (int i = 0; i <= rows; ++i) fit[static_cast<size_t>(i)] = {std::min(depth, i * kRowStep), 1.0, std::min(depth, i * kRowStep)};
  auto clear = [&](double scale, double cloth_depth, double fall) {
    for (int k = 0; k < 36; ++k) {
      const double th = 2 * std::numbers::pi * k / 36;
      const Vec3 p = ring.ring_center + lean * cloth_depth +
                     Vec3((scale * rx - 0.5 * clearance) * std::sin(th), -fall, (scale * rz - 0.5 * clearance) * std::cos(th));
      if (p.y() > 0.15 && body.signed_distance(p, nullptr) < 0) return false;
    }
    return true;
  };
  // Twice: the rows' heights depend on how far the rows above slope in.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> scale(fit.size(), 1.0);
    for (size_t i = 0; i < fit.size(); ++i) {
      double k = 1.0;
      while (k - kScaleStep >= kLeastFit - 1e-9 && clear(k - kScaleStep, fit[i].depth, fit[i].fall)) k -= kScaleStep;
      scale[i] = k;
    }
    for (size_t i = 1; i < fit.size(); ++i) scale[i] = std::max(scale[i], scale[i - 1]);
    // From its widest row down (the hips) it is the tube.
    const size_t widest = static_cast<size_t>(std::max_element(scale.begin(), scale.end()) - scale.begin());
    for (size_t i = widest; i < fit.size(); ++i) scale[i] = 1.0;
    for (size_t i = fit.size() - 1; i-- > 0;)
      scale[i] = std::max(scale[i], scale[i + 1] - (fit[i + 1].depth - fit[i].depth) * kMaxFitSlope / mean_r);
    double fall = 0;
    for (size_t i = 0; i < fit.size(); ++i) {
      if (i > 0) {
        const double step = fit[i].depth - fit[i - 1].depth;
        const double in = mean_r * (scale[i] - scale[i - 1]);
        fall += std::sqrt(std::max(0.0, step * step - in * in));
      }
      fit[i].scale = scale[i];
      fit[i].fall = fall;
    }
  }
  if (fit.front().scale > 0.99) return {};
  return fit;
}

}  // namespace

void Compiler::place(const ast::Action& a, const Selection& subject, const SourceFile& f) {
  GarmentState* g = garment(subject.garment);
  if (!g) return;
  // `place GARMENT ...` places it centred; `place PART at LANDMARK` places the
  // whole garment so that this part is at the landmark.
  const bool whole = subject.nodes.size() == g->pattern->node_count();
  if (!whole && !clause(a, "at")) {
    diags_.error(&f, a.subject ? a.subject->span : a.span, "D0506", "`place ... around` puts a whole garment in place")
        .help(fmt::format("write `place {} around ...`", g->name));
    return;
  }
  if (any_action_) {
    diags_.error(&f, a.span, "D0506", "`place` sets where a garment starts; it must come before the first action");
    return;
  }
  if (g->placed_explicitly) {
    diags_.error(&f, a.span, "D0506", fmt::format("`{}` is already placed", g->name));
    return;
  }
  g->placed_explicitly = true;
  double clearance = 0.02;
  if (auto* c = clause(a, "clearance"); c && c->value) {
    if (auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`clearance`", f)) clearance = *q;
  }
  const PatternInfo& pat = *g->pattern;
  size_t n = pat.node_count();
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(pat.node_uv(i));
    hi = hi.cwiseMax(pat.node_uv(i));
  }
  std::vector<Vec3> pos(n);
  std::optional<Landmark> placed_ring;
  std::vector<int> free_end_top;  // round a ring: the free ends' top-edge nodes
  if (auto* c = clause(a, "around"); c && c->value) {
    std::string ring_name;
    auto ring = expect_landmark(*c->value, f, &ring_name, Landmark::Kind::Ring);
    if (!ring) return;
    placed_ring = ring;
    double flare = 0;
    if (auto* fc = clause(a, "flare"); fc && fc->value) {
      if (auto q = expect_quantity(eval(*fc->value, f), Dimension::angle(), "`flare`", f)) flare = *q;
    }
    // The canonical start of the Indian paper: a C-shaped band round the ring
    // (85% of its perimeter, open at the front), extruded down (and flared
    // like a cone if asked); the rest of the length hangs out at the front
    // as free ends. Without a flare the band is a straight tube, wide enough
    // for every ring of the body it hangs past (the hips below the waist),
    // so that each row is the same length round and a wrap can lay the ends
    // on round it without stretching the lower rows.
    double rx = ring->ring_radius_x, rz = ring->ring_radius_z;
    Vec3 lean = Vec3::Zero();  // the band's centre's move (x, z) for each metre down
    if (flare == 0) {
      const double depth = hi.y() - lo.y();
      for (const auto& name : body_->landmark_names()) {
        auto other = body_->landmark(name);
        if (!other || other->kind != Landmark::Kind::Ring) continue;
        const double below = ring->ring_center.y() - other->ring_center.y();
        if (below <= 0 || below > depth) continue;
        rx = std::max(rx, other->ring_radius_x + std::abs(other->ring_center.x() - ring->ring_center.x()));
        rz = std::max(rz, other->ring_radius_z + std::abs(other->ring_center.z() - ring->ring_center.z()));
      }
      // And clear of the legs where they stand wider than the hips (a wide
      // stance): widened until every row is outside the body, up to half
      // as wide again. Not for the feet: the hem may rest on them.
      auto clear = [&](double sx, double sz, const Vec3& tilt) {
        for (double drop = 0; drop <= depth; drop += 0.05)
          for (int k = 0; k < 36; ++k) {
            const double th = 2 * std::numbers::pi * k / 36;
            const Vec3 p = ring->ring_center + tilt * drop +
                           Vec3((sx + clearance * 0.5) * std::sin(th), -drop, (sz + clearance * 0.5) * std::cos(th));
            if (p.y() > 0.15 && body_->signed_distance(p, nullptr) < 0) return false;
          }
        return true;
      };
      // The least growth (in steps of 2 %) that clears, below `below`.
      auto least_grow = [&](const Vec3& tilt, double below) {
        double grow = 1.0;
        while (grow < below - 1e-9 && !clear(rx * grow, rz * grow, tilt)) grow += 0.02;
        return grow;
      };
      double grow = least_grow(Vec3::Zero(), 1.5);
      // Legs that stand behind the waist (or in front of it) are cleared by
      // leaning the band back (or forward) with them, row by row from the
      // top edge down, rather than by widening it all: the top stays round
      // the waist. At most 20 cm a metre, where the cloth's upright threads
      // are 2 % long.
      if (grow > 1.0) {
        for (double tz = -0.20; tz <= 0.20 + 1e-9; tz += 0.02) {
          if (std::abs(tz) < 1e-9) continue;
          const double g2 = least_grow(Vec3(0, 0, tz), grow);  // below `grow` only if it clears
          if (g2 < grow - 1e-9) {
            grow = g2;
            lean = Vec3(0, 0, tz);
          }
        }
      }
      rx *= grow;
      rz *= grow;
    }
    rx += clearance;
    rz += clearance;
    std::vector<sched::BandRow> fit;
    // Drawn in to the body only where a tucked wrap will hold it there: a
    // band drawn in and let go springs back out to the tube, pushing what
    // lies over it away (the monk sari's end came off the shoulder on four
    // presets at draft).
    if (flare == 0 && wrapped_and_tucked(g->name, ring_name))
      fit = fit_band_to_body(*body_, *ring, rx, rz, lean, hi.y() - lo.y(), clearance);
    double perim = std::numbers::pi * (3 * (rx + rz) - std::sqrt((3 * rx + rz) * (rx + 3 * rz)));
    double length = hi.x() - lo.x();
    double band = std::min(length, 0.85 * perim);
    double u0 = lo.x() + (length - band) / 2;  // both ends free by default
    if (auto* lc = clause(a, "leaving"); lc && lc->value) {
      auto free_sel = expect_selection(*lc->value, f);
      if (!free_sel) return;
      double fu = 0;
      for (int i : free_sel->nodes) fu += pat.node_uv(static_cast<size_t>(i)).x();
      fu /= static_cast<double>(free_sel->nodes.size());
      // The end left free takes all the spare length; the other end is tucked in at the front.
      u0 = fu < (lo.x() + hi.x()) / 2 ? hi.x() - band : lo.x();
    }
    // Arc-length parametrisation of the ellipse from the front-right round the back to the front-left.
    const int kSamples = 720;
    std::vector<double> ang(kSamples + 1), cum(kSamples + 1, 0);
    double gap = 2 * std::numbers::pi * 0.15 / 2;  // half the opening, in angle
    for (int i = 0; i <= kSamples; ++i) {
      ang[static_cast<size_t>(i)] = -(std::numbers::pi - gap) + (2 * (std::numbers::pi - gap)) * i / kSamples;
      if (i > 0) {
        double a0 = ang[static_cast<size_t>(i - 1)], a1 = ang[static_cast<size_t>(i)];
        cum[static_cast<size_t>(i)] = cum[static_cast<size_t>(i - 1)] +
                                      std::hypot(rx * (std::sin(a1) - std::sin(a0)), rz * (std::cos(a1) - std::cos(a0)));
      }
    }
    // Angle measured from the back (-z), so the opening is at the front.
    auto ellipse_at = [&](double s, double grow, Vec3* tangent) {
      s = std::clamp(s, 0.0, cum.back());
      size_t k = static_cast<size_t>(std::lower_bound(cum.begin(), cum.end(), s) - cum.begin());
      k = std::clamp<size_t>(k, 1, kSamples);
      double t = (s - cum[k - 1]) / std::max(1e-12, cum[k] - cum[k - 1]);
      double th = ang[k - 1] + t * (ang[k] - ang[k - 1]);
      if (tangent) *tangent = Vec3(rx * std::cos(th), 0, rz * std::sin(th)).normalized();
      return Vec3(ring->ring_center.x() - (rx + grow) * std::sin(th), ring->ring_center.y(),
                  ring->ring_center.z() - (rz + grow) * std::cos(th));
    };
    // Each row of the cloth lies on the ellipse grown by the flare at its
    // drop, and keeps its length: lower rows cover less of the (larger)
    // ellipse, so the band is not stretched; the rest of each row goes on
    // as a free end from where its part of the band stops.
    // A cloth shorter than the band goes part of the way round, unstretched
    // (the cloth's u is arc length round the ellipse).
    const double s_mid = cum.back() / 2, u_mid = u0 + band / 2;
    // The angle round the ellipse at arc length s.
    auto angle_at = [&](double s) {
      s = std::clamp(s, 0.0, cum.back());
      size_t k = static_cast<size_t>(std::lower_bound(cum.begin(), cum.end(), s) - cum.begin());
      k = std::clamp<size_t>(k, 1, kSamples);
      const double t = (s - cum[k - 1]) / std::max(1e-12, cum[k] - cum[k - 1]);
      return ang[k - 1] + t * (ang[k] - ang[k - 1]);
    };
    g->band_u_mid = u_mid;
    if (flare == 0) {
      GarmentState::RingBand rb;
      rb.ring = ring_name;
      rb.centre = ring->ring_center;
      rb.rx = rx;
      rb.rz = rz;
      rb.angle_low = angle_at(s_mid - band / 2);
      rb.angle_high = angle_at(s_mid + band / 2);
      rb.u_low = u0;
      rb.u_high = u0 + band;
      rb.v_top = lo.y();
      rb.opening = 2 * gap;
      rb.lean = lean;
      rb.fit = fit;
      g->ring_band = rb;
    }
    for (size_t i = 0; i < n; ++i) {
      Vec2 uv = pat.node_uv(i);
      double v = uv.y() - lo.y();
      double drop = v * std::cos(flare), grow = v * std::sin(flare);
      // A fitted band's row: its ellipse scaled about the ring's centre, and
      // the height it falls to (a flared band is not fitted).
      const sched::BandRow row = sched::band_row_at(fit, drop);
      auto fitted = [&](Vec3 q) {
        const Vec3 o = ring->ring_center;
        return Vec3(o.x() + row.scale * (q.x() - o.x()), q.y(), o.z() + row.scale * (q.z() - o.z()));
      };
      const double fall = row.fall;
      const double ratio = (rx + rz) / (rx + rz + 2 * grow);  // row perimeter against the top's, near enough
      const double half = band / 2 * ratio;                    // half the row's band, in top-row arc length
      double s = s_mid + (uv.x() - u_mid) * ratio;
      Vec3 p;
      if (s < s_mid - half || s > s_mid + half) {
        // A free end: out from the band's end along its tangent, turned
        // forward so the ends stand out in front (the paper's Figure 6).
        // Every row leaves in the top row's direction, so the end stays flat.
        Vec3 tan;
        const bool before = s < s_mid - half;
        ellipse_at(before ? s_mid - band / 2 : s_mid + band / 2, 0.0, &tan);
        Vec3 e = fitted(ellipse_at(before ? s_mid - half : s_mid + half, grow, nullptr));
        double out = std::abs(uv.x() - u_mid) - band / 2;
        Vec3 dir = before ? Vec3(-tan) : tan;
        dir.y() = 0;
        dir = dir.normalized();
        Vec3 d2 = (dir * 0.3 + Vec3(0, 0, 1) * 0.7).normalized();
        p = e + d2 * std::max(0.0, out);
        if (v <= 1e-9) free_end_top.push_back(static_cast<int>(i));
        // Let go, it hangs from the band's end, the rest on the ground.
        const double ground = g->setup.material.thickness * 2 + 0.005;
        const double hang = std::max(0.0, std::min(std::max(0.0, out), e.y() - fall - ground));
        Vec3 along_floor = d2;
        along_floor.y() = 0;
        Vec3 fell = e + along_floor.normalized() * (std::max(0.0, out) - hang);
        fell.y() = std::max(ground, e.y() - fall - hang);
        fell += lean * drop;
        if (g->fallen.size() != n) {
          g->fallen.assign(n, Vec3::Zero());
          g->free_end.assign(n, 0);
        }
        g->fallen[i] = fell;
        // (A node at the band's very end, out by a rounding error, is the band's.)
        g->free_end[i] = out > 1e-6 ? (before ? 1 : 2) : 0;
      } else {
        p = fitted(ellipse_at(s, grow, nullptr));
      }
      p.y() -= fall;
      p += lean * drop;
      pos[i] = p;
    }
    if (ring->ring_center.y() - (hi.y() - lo.y()) < 0.02) {
      diags_.warning(&f, a.span, "D0507",
                     fmt::format("`{}` is {:.2f} m deep but the {} is only {:.2f} m above the ground: the cloth will pile on the floor",
                                 g->name, hi.y() - lo.y(), ring_name, ring->ring_center.y()))
          .help(fmt::format("make the garment shallower, e.g. `min(1.1 m, body.{}_height - 10 cm)`", ring_name));
    }
    g->setup.placement = fmt::format("around {}{}", ring_name, fit.empty() ? "" : ", drawn in to the body above its widest row");
  } else if (auto* c2 = clause(a, "at"); c2 && c2->value) {
    std::string lm_name;
    auto lm = expect_landmark(*c2->value, f, &lm_name);
    if (!lm) return;
    if (!clause(a, "clearance")) clearance = 0.05;
    // Flat, perpendicular to the landmark's normal: level over a top, hanging
    // down in front of (or behind) a body.
    Vec3 nrm = lm->normal.normalized();
    Vec3 udir, vdir;
    Vec3 origin = lm->point + nrm * clearance;
    if (std::abs(nrm.y()) > 0.7) {
      udir = Vec3::UnitX();
      vdir = nrm.y() > 0 ? Vec3(Vec3::UnitZ()) : Vec3(-Vec3::UnitZ());
      Vec2 mid = (lo + hi) / 2;
      for (size_t i = 0; i < n; ++i) {
        Vec2 uv = pat.node_uv(i) - mid;
        pos[i] = origin + udir * uv.x() + vdir * uv.y();
      }
    } else {
      nrm.y() = 0;
      nrm.normalize();
      origin = lm->point + nrm * clearance;
      udir = Vec3::UnitY().cross(nrm).normalized();
      vdir = -Vec3::UnitY();
      double mid_u = (lo.x() + hi.x()) / 2;
      if (!whole) {
        mid_u = 0;
        for (int nd : subject.nodes) mid_u += pat.node_uv(static_cast<size_t>(nd)).x();
        mid_u /= static_cast<double>(subject.nodes.size());
      }
      // Hanging with its top edge at the landmark's height, raised if it would
      // reach the ground.
      double top = std::max(origin.y(), (hi.y() - lo.y()) + 0.02);
      origin.y() = top;
      for (size_t i = 0; i < n; ++i) {
        Vec2 uv = pat.node_uv(i);
        pos[i] = origin + udir * (uv.x() - mid_u) + vdir * (uv.y() - lo.y());
      }
    }
    // A flat start stays flat. Where the body reaches through the sheet as
    // it was put (a hand hanging beside the hip), the whole sheet stands
    // further out along the landmark's normal until it clears; pushing out
    // only the nodes inside, each along the body's own normal, would crease
    // the sheet round the limb and through itself.
    const double want = g->setup.material.thickness * 2 + 0.005;
    for (int pass = 0; pass < 16; ++pass) {
      double deficit = 0;
      for (const auto& p : pos) deficit = std::max(deficit, want - body_->signed_distance(p, nullptr));
      if (deficit <= 0) break;
      for (auto& p : pos) p += nrm * (deficit + 0.002);
    }
    g->setup.placement = fmt::format("flat at {}", lm_name);
  }
  // Nothing starts inside the body.
  for (auto& p : pos) {
    Vec3 nrm;
    double d = body_->signed_distance(p, &nrm);
    double want = g->setup.material.thickness * 2 + 0.005;
    if (d < want) p += nrm * (want - d);
    p.y() = std::max(p.y(), 0.005);
  }
  g->nominal = pos;
  g->setup.initial_positions = pos;
  // Held where it was put: round a ring the band's top edge stays like a
  // waistband; a flat start is held by its top edge until the first action.
  const bool ring = clause(a, "around") != nullptr;
  std::vector<int> held;
  double v_top = lo.y() + 1e-9;
  if (!ring) {
    for (size_t i = 0; i < n; ++i)
      if (pat.node_uv(i).y() <= v_top) held.push_back(static_cast<int>(i));
  } else if (placed_ring) {
    // Only the band round the body, not the free ends.
    const Landmark& r = *placed_ring;
    for (size_t i = 0; i < n; ++i) {
      if (pat.node_uv(i).y() > v_top) continue;
      Vec3 d = pos[i] - r.ring_center;
      d.y() = 0;
      double ex = d.x() / (r.ring_radius_x + 0.1), ez = d.z() / (r.ring_radius_z + 0.1);
      if (ex * ex + ez * ez <= 1.0) held.push_back(static_cast<int>(i));
    }
  }
  // A hold from t = 0 where the nodes were put; `until_first_action` ones
  // let go as the first action takes the garment in hand.
  auto hold = [&](std::vector<int> nodes, sched::TrackKind kind, bool until_first_action) {
    if (nodes.empty()) return;
    sched::Track t;
    t.garment = g->name;
    t.nodes = std::move(nodes);
    t.kind = kind;
    t.verb = "place";
    t.start = 0;
    t.end = 0;
    t.from_current = true;
    t.keep_shape = true;
    add_track(t, f, a.span);
    if (until_first_action) first_action_holds_[g->name].push_back(tracks_.size() - 1);
  };
  hold(held, ring ? sched::TrackKind::Tuck : sched::TrackKind::Drive, !ring);
  // The dresser holds the free ends out, poised, until the draping begins.
  hold(free_end_top, sched::TrackKind::Drive, true);
}

double Compiler::free_cloth(const GarmentState& g, const Selection& subject, double start) {
  Vec2 uv_end = Vec2::Zero();
  for (int nd : subject.nodes) uv_end += g.pattern->node_uv(static_cast<size_t>(nd));
  uv_end /= static_cast<double>(subject.nodes.size());
  std::vector<char> in_subject(g.pattern->node_count(), 0);
  for (int nd : subject.nodes) in_subject[static_cast<size_t>(nd)] = 1;
  double free_len = std::numeric_limits<double>::infinity();
  const auto& lets_go = first_action_holds_[g.name];  // lets go as this action starts
  for (size_t k = 0; k < tracks_.size(); ++k) {
    const auto& pt = tracks_[k];
    if (pt.track.garment != g.name || pt.track.release <= start) continue;
    if (std::find(lets_go.begin(), lets_go.end(), k) != lets_go.end()) continue;
    for (int nd : pt.track.nodes)
      if (!in_subject[static_cast<size_t>(nd)])
        free_len = std::min(free_len, (g.pattern->node_uv(static_cast<size_t>(nd)) - uv_end).norm());
  }
  return free_len;
}

bool Compiler::lay_wrap(const ast::Action& a, const Selection& subject, GarmentState& g, const std::string& ring_name,
                        double turns, double start, double dur, const SourceFile& f, ActionResult* res) {
  if (!g.ring_band || g.ring_band->ring != ring_name || clause(a, "direction")) return false;
  const GarmentState::RingBand& rb = *g.ring_band;
  const PatternInfo& pat = *g.pattern;
  double u = 0;
  for (int nd : subject.nodes) u += pat.node_uv(static_cast<size_t>(nd)).x();
  u /= static_cast<double>(subject.nodes.size());
  const bool low = u < rb.u_low;
  if (!low && u <= rb.u_high) return false;  // not a free end
  const double thick = g.setup.material.thickness;
  sched::Lay lay;
  lay.centre = rb.centre;
  lay.rx = rb.rx;
  lay.rz = rb.rz;
  lay.start_angle = low ? rb.angle_low : rb.angle_high;
  lay.direction = low ? -1 : 1;
  lay.opening = rb.opening;
  lay.lean = rb.lean;
  lay.fit = rb.fit;
  // Far enough apart that the layers never touch as they are laid, and
  // close enough to look wound, not coiled. The solver keeps cloth apart by
  // its thickness but at least 0.15 of the mean edge (a coarse mesh's edges
  // cut corners), so the layers start twice that apart.
  double mean_edge = 0;
  {
    size_t edges = 0;
    for (const auto& tri : pat.triangles())
      for (int e = 0; e < 3; ++e, ++edges)
        mean_edge += (pat.node_uv(static_cast<size_t>(tri[static_cast<size_t>(e)])) -
                      pat.node_uv(static_cast<size_t>(tri[static_cast<size_t>((e + 1) % 3)])))
                         .norm();
    mean_edge /= static_cast<double>(std::max<size_t>(edges, 1));
  }
  lay.gap = std::max(3 * thick + 0.004, 0.3 * mean_edge);
  sched::Track t;
  t.garment = g.name;
  t.verb = "wrap";
  t.start = start;
  t.end = start + dur;
  double free_len = 0;
  for (size_t i = 0; i < pat.node_count(); ++i) {
    const Vec2 uv = pat.node_uv(i);
    const double d = low ? rb.u_low - uv.x() : uv.x() - rb.u_high;
    if (d <= 1e-9) continue;
    t.nodes.push_back(static_cast<int>(i));
    lay.distance.push_back(d);
    lay.drop.push_back(uv.y() - rb.v_top);
    free_len = std::max(free_len, d);
  }
  // `turns` 0: as far as the cloth goes (no `turns` given).
  const double wanted = turns > 0 ? sched::LayPath(lay).length_for_turns(turns) : free_len;
  lay.length = std::min(wanted, free_len);
  if (turns <= 0 && !clause(a, "over")) {
    t.end = start + kWrapSecondsPerTurn * std::max(0.25, free_len / sched::LayPath(lay).length_for_turns(1.0));
  }
  // `wrap ... then tuck`: the end is tucked in, so the wrap goes on round
  // until it is reached (a dresser does not leave a loose length to tuck).
  if (a.then && a.then->verb == ast::Verb::Tuck) lay.length = free_len;
  if (wanted > free_len + 0.05) {
    diags_.warning(&f, a.span, "D0508",
                   fmt::format("{:g} turns round the {} take about {:.2f} m of cloth, but only {:.2f} m is free beyond the "
                               "band: it goes about {:.1f} turns round",
                               turns, ring_name, wanted, free_len, turns * free_len / wanted))
        .help("wrap fewer `turns`, or make the garment longer");
  }
  // Laid on, the cloth is let go (the end and the top edge stay held, below).
  t.release = t.end;
  t.release_fade = 0.3;
  t.lay = lay;
  const sched::LayPath path(lay);
  std::vector<Vec3> final_pos;
  for (size_t k = 0; k < t.nodes.size(); ++k) final_pos.push_back(path.at(lay.length, lay.distance[k], lay.drop[k]));
  Selection laid{g.name, t.nodes};
  // The band is held still while the layers go on over it: free, it would
  // sway out into their way.
  sched::Track band;
  band.garment = g.name;
  band.verb = "wrap";
  band.start = band.end = start;
  band.release = t.end;
  band.release_fade = 0.3;
  band.from_current = true;
  band.keep_shape = true;
  {
    std::vector<char> in_lay(pat.node_count(), 0);
    for (int nd : t.nodes) in_lay[static_cast<size_t>(nd)] = 1;
    for (const auto& pt : tracks_)
      if (pt.track.garment == g.name && pt.track.release > start)
        for (int nd : pt.track.nodes) in_lay[static_cast<size_t>(nd)] = 1;  // held already (the band's top edge)
    for (size_t i = 0; i < pat.node_count(); ++i)
      if (!in_lay[i]) band.nodes.push_back(static_cast<int>(i));
  }
  add_track(t, f, a.span);
  if (!band.nodes.empty()) add_track(band, f, a.span);
  set_nominal(laid, final_pos);
  // What is wound round stays at the waist as the band does: its top edge is
  // held where it was laid (what goes on beyond hangs free).
  sched::Track hold;
  hold.garment = g.name;
  hold.verb = "wrap";
  hold.kind = sched::TrackKind::Tuck;  // tucked in with the band: a bare `release` leaves it
  hold.start = hold.end = t.end;
  hold.from_current = true;
  hold.keep_shape = true;
  for (size_t k = 0; k < t.nodes.size(); ++k)
    if (t.lay->drop[k] <= 1e-9 && t.lay->distance[k] <= lay.length + 1e-9) hold.nodes.push_back(t.nodes[k]);
  if (!hold.nodes.empty()) add_track(hold, f, a.span);
  g.laid.assign(pat.node_count(), 0);
  for (size_t k = 0; k < t.nodes.size(); ++k)
    if (t.lay->distance[k] <= lay.length + 1e-9) g.laid[static_cast<size_t>(t.nodes[k])] = 1;
  res->end = t.end;
  res->subject = subject;
  res->landmark = body_->landmark(ring_name);
  if (res->landmark) res->landmark->point = path.at(lay.length, lay.length, 0);
  res->landmark_name = ring_name;
  hand_ = subject;
  phases_.push_back({start, res->end, ref(f, a.span)});
  return true;
}

ActionResult Compiler::action(const ast::Action& a, ActionContext ctx) {
  const SourceFile& f = *ctx.file;
  ActionResult res;
  res.end = ctx.start;
  if (!check_clauses(a, f)) {
    res.ok = false;
    return res;
  }
  const VerbSpec& spec = verb_spec(a.verb);
  if (a.verb == ast::Verb::Settle) {
    if (!a.subject) {
      diags_.error(&f, a.verb_ident.span, "D0503", "`settle` needs a time").help("e.g. `settle 2 s`");
      res.ok = false;
      return res;
    }
    Value v = eval(*a.subject, f);
    auto q = expect_quantity(v, Dimension::time(), "`settle`", f);
    if (!q || *q < 0) {
      if (q) diags_.error(&f, a.subject->span, "D0305", "`settle` needs a time of zero or more");
      res.ok = false;
      return res;
    }
    res.end = ctx.start + *q;
    phases_.push_back({ctx.start, res.end, ref(f, a.span), /*settling=*/true});
    return res;
  }
  if (a.verb == ast::Verb::Release) {
    double t = start_time(a, f, ctx.start);
    double fade = 0.25;
    if (auto* c = clause(a, "over"); c && c->value) {
      if (auto q = expect_quantity(eval(*c->value, f), Dimension::time(), "`over`", f)) fade = *q;
    }
    std::optional<Selection> what;
    if (a.subject) {
      what = expect_selection(*a.subject, f);
      if (!what) {
        res.ok = false;
        return res;
      }
    } else if (ctx.chain_subject) {
      what = ctx.chain_subject;  // `throw ... then release`: lets go of what was thrown
    }
    int released = 0;
    std::set<int> set;
    if (what) set.insert(what->nodes.begin(), what->nodes.end());
    for (auto& pt : tracks_) {
      auto& tr = pt.track;
      if (tr.release <= t) continue;
      if (what) {
        if (tr.garment != what->garment) continue;
        if (!std::any_of(tr.nodes.begin(), tr.nodes.end(), [&](int n) { return set.count(n) > 0; })) continue;
      } else if (tr.kind == sched::TrackKind::Tuck) {
        continue;  // a bare `release` opens the hands; tucks stay tucked
      }
      if (tr.end > t + 1e-9) {
        diags_.error(&f, a.span, "D0505", fmt::format("cannot release nodes that `{}` is still moving (until {:.2f} s)", tr.verb, tr.end))
            .note_at(pt.file, pt.span, "that action is here");
        res.ok = false;
        return res;
      }
      tr.release = t;
      tr.release_fade = fade;
      ++released;
    }
    if (released == 0) {
      // The action that last held these nodes, if one did: it let go
      // already (a `move` lets go when it ends, a `throw` ... `release
      // after pass` on the way), and saying so is what a newcomer needs.
      const PendingTrack* let_go = nullptr;
      if (what)
        for (const auto& pt : tracks_) {
          if (pt.track.garment != what->garment || pt.track.kind == sched::TrackKind::Tuck || pt.track.verb == "place")
            continue;
          if (!std::any_of(pt.track.nodes.begin(), pt.track.nodes.end(), [&](int n) { return set.count(n) > 0; })) continue;
          if (!let_go || pt.track.release >= let_go->track.release) let_go = &pt;
        }
      auto& d = diags_.error(&f, a.span, "D0505", what ? "these nodes are not held at this point" : "nothing is held at this point");
      if (let_go) {
        d.note_at(let_go->file, let_go->span,
                  fmt::format("`{}` already let go of them at {:.2f} s: there is nothing left to release",
                              let_go->track.verb, let_go->track.release));
        d.help("leave out this `release`, or keep them held by the action before (a `pin` holds until released)");
      } else {
        d.help("`release` lets go of nodes that a `pin`, `slide`, `wrap` or `lift` still holds");
      }
      res.ok = false;
      return res;
    }
    hand_.reset();
    res.end = t + fade;
    phases_.push_back({t, res.end, ref(f, a.span)});
    return res;
  }

  auto subject = resolve_subject(a, ctx);
  if (!subject) {
    res.ok = false;
    return res;
  }
  GarmentState* g = garment(subject->garment);
  if (!g) {
    res.ok = false;
    return res;
  }
  // The action's subject, for what its tracks let go of (add_track).
  acting_subject_ = *subject;
  if (a.verb == ast::Verb::Place) {
    place(a, *subject, f);
    res.subject = subject;
    return res;
  }
  if (a.verb != ast::Verb::Fold && a.verb != ast::Verb::Pleat) grip(*g, &*subject);
  any_action_ = true;
  double start = start_time(a, f, ctx.start);
  double clearance = 0.03;
  if (auto* c = clause(a, "clearance"); c && c->value) {
    if (auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`clearance`", f)) clearance = *q;
  }
  const double thick = g->setup.material.thickness;
  Vec3 from = centre(*subject);
  std::optional<double> carried_dy;  // the whole garment moves up (or down) with its subject
  std::vector<Vec3> start_pos;
  for (int nd : subject->nodes) start_pos.push_back(g->nominal[static_cast<size_t>(nd)]);

  sched::Track t;
  t.garment = g->name;
  t.nodes = subject->nodes;
  t.verb = spec.name;
  t.start = start;
  double dur = duration(a, f, spec.default_duration);
  std::optional<Landmark> target_lm;
  std::string target_name;
  bool hands_free_after = false;

  auto landmark_clause = [&](const char* kw, std::optional<Landmark::Kind> kind) -> std::optional<Landmark> {
    const ast::Clause* c = clause(a, kw);
    if (!c || !c->value) return std::nullopt;
    return expect_landmark(*c->value, f, &target_name, kind);
  };
  auto gather = [&](double factor) {
    t.target_offsets.clear();
    for (const auto& p : start_pos) t.target_offsets.push_back((p - from) * factor);
  };
  // Drawn along the path top first (`Track::trail`): the node of least v
  // (the top, as the cloth hangs) leads, and each other follows as far
  // behind as it lies from the top in the flat cloth, times `scale`
  // (scale < 1: gathered on the way). Returns how far the farthest lies
  // from the top in the flat cloth.
  auto draw_top_first = [&](double scale) {
    t.target_offsets.clear();
    t.trail.clear();
    size_t top = 0;
    for (size_t i = 0; i < subject->nodes.size(); ++i)
      if (g->pattern->node_uv(static_cast<size_t>(subject->nodes[i])).y() <
          g->pattern->node_uv(static_cast<size_t>(subject->nodes[top])).y())
        top = i;
    const Vec2 uv_top = g->pattern->node_uv(static_cast<size_t>(subject->nodes[top]));
    double far = 0;
    for (int nd : subject->nodes) {
      const double d = (g->pattern->node_uv(static_cast<size_t>(nd)) - uv_top).norm();
      far = std::max(far, d);
      t.trail.push_back(d * scale);
    }
    return far;
  };
  // Each node to the ring at its own bearing, `out` beyond it, a wound
  // hem's layers kept in order (turned over when it is folded up).
  auto onto_ring = [&](const Landmark& ring, double out, bool folded_up, double max_length,
                       std::vector<int>* ranks = nullptr) {
    // The garment's other cloth within 10 cm of the ring's height, where the
    // compiler expects it: the nodes go round outside it.
    std::vector<Vec3> around;
    for (const Vec3& p : rest_of(*g, subject->nodes))
      if (std::abs(p.y() - ring.ring_center.y()) < 0.10) around.push_back(p);
    return paths::onto_ring(ring, start_pos, out, std::max(3 * thick, 0.01), folded_up, max_length, around, ranks);
  };
  // How long the subject's nodes, in order, are in the flat cloth.
  auto rest_length = [&]() {
    double l = 0;
    for (size_t k = 1; k < subject->nodes.size(); ++k)
      l += (g->pattern->node_uv(static_cast<size_t>(subject->nodes[k])) -
            g->pattern->node_uv(static_cast<size_t>(subject->nodes[k - 1])))
               .norm();
    return l;
  };
  // Sets a track to bring its nodes (in order) to these points: the centre
  // to their centre, each node to its own offset from it.
  auto drive_to = [](sched::Track* track, const std::vector<Vec3>& points) {
    Vec3 c = Vec3::Zero();
    for (const auto& q : points) c += q;
    c /= static_cast<double>(std::max<size_t>(points.size(), 1));
    track->waypoints = {c};
    track->target_offsets.clear();
    for (const auto& q : points) track->target_offsets.push_back(q - c);
  };
  // Plays a hem folded up to a ring: up and out beside the cloth to
  // half-way first, then onto the ring, round outside the cloth there.
  // Returns the ring targets.
  auto ring_move = [&](const Landmark& ring, double out, double bulge) {
    // The hem goes round outside the cloth there, so round a larger ring
    // than the cloth above it: no longer than it is (with a little slack),
    // or the hands would stretch it (the lungi's hem is as long as its top).
    const double max_length = 0.95 * rest_length();
    // It ends a little under the ring: a cloth whose top is at the ring
    // (a lungi's) would have no length left for the bend of its fold.
    Landmark end_ring = ring;
    end_ring.ring_center.y() -= kHemBelowRing;
    std::vector<int> rank;
    std::vector<Vec3> to = onto_ring(end_ring, out, true, max_length, &rank);
    const size_t n = start_pos.size();
    // A turn folded up round the bend of the turn inside it at the ring
    // (the stack turned over) takes more cloth round that bend: its hem
    // comes up that much less far, or the hands would stretch it there.
    const double layer_gap = std::max(3 * thick, 0.01);
    auto round_the_bends = [&](std::vector<Vec3>* points) {
      for (size_t k = 0; k < n; ++k) (*points)[k].y() -= std::numbers::pi * layer_gap * rank[k];
    };
    round_the_bends(&to);
    // Half-way it stands out from the cloth hanging there, as the hands
    // hold it off the cloth while they bring it up: round a ring at that
    // height, `bulge` outside the cloth there, and no longer than the hem
    // either. (Half-way between start and end pushed out by the bulge, the
    // lungi's hem was to be 2.38 m round for its 2 m, and the hands waited
    // with it taut a quarter of the way up.)
    double hem_height = 0;
    for (const auto& p : start_pos) hem_height += p.y();
    hem_height /= static_cast<double>(std::max<size_t>(n, 1));
    Landmark mid_ring = ring;
    mid_ring.ring_center.y() = 0.5 * (hem_height + ring.ring_center.y());
    std::vector<Vec3> mid = onto_ring(mid_ring, out + bulge, true, max_length);
    round_the_bends(&mid);
    // A hem wound more than once round has turns hanging one over another,
    // as long as each other from the top. Folded up, the stack turns over:
    // the turn inside comes up outermost, round the bend of the turn over
    // it. So the turn outside goes first, straight up by `kFirstRise`,
    // which lifts its fold half that off the ground; the turn inside then
    // passes out under that fold, drawn together towards where it stops
    // being covered (further out, the same cloth spans a smaller angle), and
    // only then do both come up. (Brought up together, the lungi's inner
    // turn came up through the outer one and the cloth blew up.)
    const std::vector<double> under = paths::under_another_turn(ring, start_pos, 0.5);
    std::vector<std::pair<double, std::vector<Vec3>>> stages;  // (end time, targets)
    if (std::any_of(under.begin(), under.end(), [](double w) { return w > 0.0; })) {
      constexpr double kFirstRise = 0.10;
      std::vector<double> bearing(n), radius(n);
      for (size_t k = 0; k < n; ++k) {
        const Vec3 d = start_pos[k] - ring.ring_center;
        radius[k] = std::hypot(d.x(), d.z());
        bearing[k] = std::atan2(d.x(), d.z());
      }
      std::vector<Vec3> first(n), second(n);
      std::vector<double> pushed(n);
      for (size_t k = 0; k < n; ++k) {
        first[k] = start_pos[k] + (1.0 - under[k]) * Vec3(0, kFirstRise, 0);
        double outermost = radius[k];
        for (size_t j = 0; j < n; ++j)
          if (std::abs(std::remainder(bearing[j] - bearing[k], 2 * std::numbers::pi)) < 15.0 * std::numbers::pi / 180.0)
            outermost = std::max(outermost, radius[j]);
        pushed[k] = radius[k] + under[k] * (outermost - radius[k] + 2 * layer_gap);
      }
      // Bearings drawn together: walking away from each uncovered node into
      // the covered ones beside it, each step turns by the angle it turned
      // before, times the old radius over the new. (A covered run between
      // two uncovered nodes is drawn towards the later one.)
      std::vector<double> drawn = bearing;
      auto walk = [&](size_t anchor, int dir) {
        for (size_t k = anchor; k < n && (k > 0 || dir > 0);) {
          const size_t next = static_cast<size_t>(static_cast<long>(k) + dir);
          if (next >= n || under[next] <= 0.0) break;
          const double turn = std::remainder(bearing[next] - bearing[k], 2 * std::numbers::pi);
          drawn[next] = drawn[k] + turn * 0.5 * (radius[k] + radius[next]) / (0.5 * (pushed[k] + pushed[next]));
          k = next;
        }
      };
      for (size_t k = 0; k < n; ++k)
        if (under[k] <= 0.0) {
          walk(k, +1);
          walk(k, -1);
        }
      for (size_t k = 0; k < n; ++k)
        second[k] = Vec3(ring.ring_center.x() + pushed[k] * std::sin(drawn[k]), first[k].y(),
                         ring.ring_center.z() + pushed[k] * std::cos(drawn[k]));
      stages.push_back({start + 0.15 * dur, first});
      stages.push_back({start + 0.3 * dur, second});
      stages.push_back({start + 0.65 * dur, mid});
    } else {
      stages.push_back({start + 0.5 * dur, mid});
    }
    double from_time = start;
    for (const auto& [until, points] : stages) {
      sched::Track stage = t;
      stage.start = from_time;
      stage.end = until;
      stage.release = sched::kForever;
      drive_to(&stage, points);
      add_track(stage, f, a.span);
      from_time = until + 1e-6;
    }
    t.start = from_time;
    drive_to(&t, to);
    return to;
  };

  switch (a.verb) {
    case ast::Verb::Pin:
    case ast::Verb::Move: {
      target_lm = landmark_clause("to", Landmark::Kind::Point);
      if (!target_lm) {
        res.ok = false;
        return res;
      }
      Vec3 to = target_lm->point + target_lm->normal * (thick * 2 + 0.005);
      // `via PLACE`: the hands take the cloth past that place on the way,
      // `clearance` out from the body there (`pin P_S to shoulder.right via
      // back.upper` goes across the back, not over the chest), each leg
      // kept out of the body.
      if (const ast::Clause* c = clause(a, "via"); c && c->value) {
        std::string via_name;
        auto via = expect_landmark(*c->value, f, &via_name, Landmark::Kind::Point);
        if (!via) {
          res.ok = false;
          return res;
        }
        const Vec3 past = via->point + via->normal * std::max(clearance, thick * 2 + 0.005);
        t.waypoints = paths::straight(*body_, from, past, clearance);
        const auto rest = paths::straight(*body_, past, to, clearance);
        t.waypoints.insert(t.waypoints.end(), rest.begin(), rest.end());
      } else {
        t.waypoints = paths::straight(*body_, from, to, clearance);
      }
      if (a.verb == ast::Verb::Move) {
        t.release = start + dur;
        hands_free_after = true;
      } else {
        hands_free_after = true;
      }
      break;
    }
    case ast::Verb::Lift: {
      if (const ast::Clause* c = clause(a, "by"); c && c->value) {
        auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`by`", f);
        if (!q) {
          res.ok = false;
          return res;
        }
        t.waypoints = {from + Vec3(0, *q, 0)};
        // A flat start hangs from the edge it is held by: that edge lifted
        // (or lowered) first of all carries the whole cloth with it, and
        // what would go below the ground lies on it. The plan follows, so
        // that what comes next (a fold gathered where the hands are) starts
        // from where the cloth now hangs.
        if (!g->acted) {
          std::set<int> lifted(subject->nodes.begin(), subject->nodes.end());
          bool holds_all = false;
          if (auto it = first_action_holds_.find(g->name); it != first_action_holds_.end()) {
            holds_all = true;
            for (size_t idx : it->second)
              for (int nd : tracks_[idx].track.nodes) holds_all = holds_all && lifted.count(nd) > 0;
          }
          if (holds_all) carried_dy = *q;
        }
        // Raised as it is: a hem lifted by its whole length keeps its
        // spread (gathering it would pull it through the legs); a small
        // grip is gathered in the hand. How wide the grip is, is measured
        // in the cloth (a hem round the body is narrower across than long).
        std::vector<Vec3> flat;
        for (int nd : subject->nodes) {
          const Vec2 uv = g->pattern->node_uv(static_cast<size_t>(nd));
          flat.emplace_back(uv.x(), uv.y(), 0);
        }
        if (spread_of(flat) <= kMaxGatheredLift) gather(0.2);
      } else {
        target_lm = landmark_clause("to", std::nullopt);
        if (!target_lm) {
          res.ok = false;
          return res;
        }
        if (target_lm->kind == Landmark::Kind::Ring) {
          // Picked up all round and folded up to the ring, outside the
          // cloth already there: the lungi's hem brought to the waist.
          ring_move(*target_lm, thick * 3 + 0.01, 0.06);
          break;
        }
        if (target_lm->kind != Landmark::Kind::Point) {
          diags_.error(&f, clause(a, "to")->value->span, "D0212",
                       fmt::format("`lift ... to` needs a point on the body or a ring round it, not the limb `{}`",
                                   target_name))
              .help("e.g. `lift lungi.edge.bottom to waist` (all round) or `to waist.front` (gathered there)");
          res.ok = false;
          return res;
        }
        t.waypoints = paths::straight(*body_, from, target_lm->point + target_lm->normal * (thick * 3 + 0.01), clearance);
        gather(0.2);  // a hem picked up is gathered in the hand
      }
      break;
    }
    case ast::Verb::Tuck: {
      target_lm = landmark_clause("at", Landmark::Kind::Point);
      if (!target_lm && clause(a, "at")) {
        res.ok = false;
        return res;
      }
      if (!target_lm && ctx.chain_landmark) {
        target_lm = ctx.chain_landmark;
        target_name = ctx.chain_landmark_name;
      }
      if (!target_lm) {
        diags_.error(&f, a.verb_ident.span, "D0503", "`tuck` needs a place: `tuck ... at waist.front`")
            .help("or chain it: `lift lungi.edge.bottom to waist.front then tuck`");
        res.ok = false;
        return res;
      }
      t.kind = sched::TrackKind::Tuck;
      const bool laid = !g->laid.empty() && std::all_of(subject->nodes.begin(), subject->nodes.end(), [&](int nd) {
        return g->laid[static_cast<size_t>(nd)] != 0;
      });
      const bool over_pleats = g->pleats_over_cloth && ctx.chain_landmark && hand_ && hand_->nodes == subject->nodes;
      if (laid || target_lm->kind == Landmark::Kind::Ring || over_pleats) {
        // An end a wrap laid on round the body is tucked in where it came
        // round: held there, just as it lies over the layers beneath. So is
        // a hem lifted to a ring all round: it came up outside the cloth
        // already there, and pushed in to the body at its own bearing it
        // would go through the waistband (the lungi blew up so).
        // Tucked where it is: an `at` somewhere else is not where it goes.
        if (laid && clause(a, "at") && target_lm->kind == Landmark::Kind::Point) {
          Vec3 end = Vec3::Zero();
          for (int nd : subject->nodes) end += g->nominal[static_cast<size_t>(nd)];
          end /= static_cast<double>(subject->nodes.size());
          // Round the body, not down it (an end's nodes hang below the tuck).
          const Vec3 at = target_lm->point;
          if (const double off = std::hypot(end.x() - at.x(), end.z() - at.z()); off > kTuckAtReach) {
            diags_.warning(&f, clause(a, "at")->value->span, "D0509",
                           fmt::format("the wrapped end is tucked in where it comes round, {:.0f} cm from {}",
                                       100 * off, target_name))
                .note("a wrapped end cannot be taken anywhere else: it lies on the layers beneath")
                .help("leave `at` out (`then tuck`), or wrap it so that it comes round there");
          }
        }
        t.end = t.start;
        t.waypoints.clear();
        t.target_offsets.clear();
        add_track(t, f, a.span);
        res.end = start;
        res.subject = subject;
        res.landmark = target_lm;
        res.landmark_name = target_name;
        hand_.reset();
        return res;
      }
      // Just under the outer layer: at the body surface, a little more than a layer out.
      Vec3 to = target_lm->point + target_lm->normal * (thick * 1.5);
      if (ctx.chain_verb == ast::Verb::Pass && ctx.chain_landmark && hand_ && hand_->nodes == subject->nodes &&
          (ctx.chain_landmark->point - target_lm->point).norm() < 1e-9) {
        // An end drawn through between the legs hangs from its top, which
        // the pass laid against the body at the place: tucked there, the top is pushed in
        // under the waistband there, and the bunch stays as it hangs (lifted
        // whole to the place, it took 15 cm more cloth than the pass had
        // brought round, and the hands waited for it).
        t.waypoints = {from + (to - (target_lm->point + target_lm->normal * kPassLaidOut(thick)))};
        hands_free_after = true;
        break;
      }
      {
        const Vec3 aimed = to;
        to = beside_held_tucks(g->name, to, from, target_lm->normal, thick * 1.5, start);
        const Vec3 approach = target_lm->point + target_lm->normal * 0.04 + (to - aimed);
        t.waypoints = paths::straight(*body_, from, approach, clearance);
      }
      t.waypoints.push_back(to);
      {
        // A handful in as it lies, a wider grip drawn together to a handful.
        double across = 0;
        for (const auto& p : start_pos) across = std::max(across, 2.0 * (p - from).norm());
        gather(across > kTuckHandful ? kTuckHandful / across : 1.0);
      }
      hands_free_after = true;
      break;
    }
    case ast::Verb::Slide: {
      std::string limb_name;
      const ast::Clause* c = clause(a, "along");
      auto limb = c && c->value ? expect_landmark(*c->value, f, &limb_name, Landmark::Kind::Chain) : std::nullopt;
      if (!limb) {
        res.ok = false;
        return res;
      }
      t.waypoints = paths::along_chain(*limb, clearance, Vec3::UnitY());
      if (clause(a, "to")) {
        target_lm = landmark_clause("to", Landmark::Kind::Point);
        if (!target_lm) {
          res.ok = false;
          return res;
        }
        t.waypoints.push_back(target_lm->point + target_lm->normal * (thick * 2 + clearance * 0.5));
      }
      break;
    }
    case ast::Verb::Wrap: {
      std::string ring_name;
      const ast::Clause* c = clause(a, "around");
      auto ring = c && c->value ? expect_landmark(*c->value, f, &ring_name, Landmark::Kind::Ring) : std::nullopt;
      // Without `turns` (only when chained to a tuck): as far as the cloth goes.
      const bool as_far_as_it_goes = !clause(a, "turns");
      auto turns = as_far_as_it_goes ? std::optional<double>(0.0)
                   : clause(a, "turns")->value
                       ? expect_quantity(eval(*clause(a, "turns")->value, f), Dimension::none(), "`turns`", f)
                       : std::nullopt;
      if (!ring || !turns) {
        res.ok = false;
        return res;
      }
      if (!as_far_as_it_goes && (*turns <= 0 || *turns > 10)) {
        diags_.error(&f, clause(a, "turns")->value->span, "D0305", "`turns` must be above 0 and at most 10");
        res.ok = false;
        return res;
      }
      // By default an end winds on the way its band already goes round.
      bool anticlockwise = true;
      if (GarmentState* gs = garment(subject->garment); gs && gs->band_u_mid) {
        double u = 0;
        for (int nd : subject->nodes) u += gs->pattern->node_uv(static_cast<size_t>(nd)).x();
        anticlockwise = u / static_cast<double>(subject->nodes.size()) > *gs->band_u_mid;
      }
      if (const ast::Clause* d = clause(a, "direction"); d && d->value) {
        Value v = eval(*d->value, f);
        if (v.kind == Value::Kind::Word && (v.text == "clockwise" || v.text == "counterclockwise" || v.text == "anticlockwise")) {
          anticlockwise = v.text != "clockwise";
        } else {
          diags_.error(&f, d->value->span, "D0403", fmt::format("`direction` is `clockwise` or `counterclockwise` (seen from above), found {}", describe_value(v)));
          res.ok = false;
          return res;
        }
      }
      if (!clause(a, "over")) dur = kWrapSecondsPerTurn * *turns;
      if (lay_wrap(a, *subject, *g, ring_name, *turns, start, dur, f, &res)) return res;
      if (as_far_as_it_goes) {
        diags_.error(&f, a.verb_ident.span, "D0503", "`wrap` needs `turns` here")
            .note(fmt::format("only a free end of a band placed round the {} is wrapped on as far as it goes", ring_name))
            .help(fmt::format("e.g. `wrap ... around {} turns 1 then tuck ...`", ring_name));
        res.ok = false;
        return res;
      }
      // The held nodes go round at their own height; the ring gives the shape
      // and the body keeps them clear where it is wider (hips).
      Landmark at_height = *ring;
      at_height.ring_center.y() = from.y();
      t.waypoints = paths::wrap(at_height, from, *turns, anticlockwise, clearance, thick * 2 + 0.004);
      for (auto& p : t.waypoints) {
        Vec3 nb;
        double d = body_->signed_distance(p, &nb);
        if (d < clearance) p += nb * (clearance - d);
      }
      // Winding takes cloth: as much as the path round the ring is long. If
      // more than lies free between this end and where the cloth is held,
      // the hands would have to stretch it.
      {
        double wound = 0;
        for (size_t k = 1; k < t.waypoints.size(); ++k) wound += (t.waypoints[k] - t.waypoints[k - 1]).norm();
        Vec2 uv_end = Vec2::Zero();
        for (int nd : subject->nodes) uv_end += g->pattern->node_uv(static_cast<size_t>(nd));
        uv_end /= static_cast<double>(subject->nodes.size());
        std::vector<char> in_subject(g->pattern->node_count(), 0);
        for (int nd : subject->nodes) in_subject[static_cast<size_t>(nd)] = 1;
        const double free_len = free_cloth(*g, *subject, start);
        if (std::isfinite(free_len) && wound > free_len) {
          diags_.warning(&f, a.span, "D0508",
                         fmt::format("{:g} turns round the {} take about {:.2f} m of cloth, but only {:.2f} m is free "
                                     "between this end and where the cloth is held",
                                     *turns, ring_name, wound, free_len))
              .help("wrap fewer `turns`, or make the garment longer");
        }
      }
      // The hand gathers what it holds into a vertical bunch as it goes: a
      // grip that kept its width would reach into the layers beneath when
      // it lies across the path (an end held out in front does).
      t.target_offsets.clear();
      for (const auto& p : start_pos) t.target_offsets.push_back(Vec3(0, (p - from).y(), 0));
      // An end wound round the body is held by hand until tucked or released.
      target_lm = *ring;
      target_lm->point = t.waypoints.back();
      target_name = ring_name;
      break;
    }
    case ast::Verb::Pass: {
      auto crotch = body_->landmark("crotch");
      target_lm = landmark_clause("to", Landmark::Kind::Point);
      if (!target_lm || !crotch) {
        if (!crotch) diags_.error(&f, a.span, "D0212", "this body has no `crotch`: cannot pass between the legs");
        res.ok = false;
        return res;
      }
      Vec3 to = target_lm->point + target_lm->normal * kPassLaidOut(thick);
      t.waypoints = paths::between_legs(*body_, from, crotch->point, to, clearance);
      // The hand draws the end through in a bunch, its top first (the top
      // as it hangs, not as it lies on the floor where it fell) and the rest
      // after it along the path, 30% as long as the end: under the crotch
      // the bunch lies along the way between the legs, and at the target it
      // hangs below the top, laid against the body. The hand has gathered
      // the end by the time it reaches the front of the crotch.
      // (Gathered into a bunch that stood upright the whole way, top 15 cm
      // above the path, the top of a dhoti's end went into the pelvis under
      // the crotch: the cloth beside it stretched until the hands waited,
      // and the tucked-back dhoti's end never came up behind. Gathered
      // tighter, 14 cm, the cloth next to it was stretched to a fan and that
      // dhoti blew up at 8 s.)
      constexpr double kGathered = 0.3;
      draw_top_first(kGathered);
      t.gather_length = std::max(0.1, (from - crotch->point).norm() - 0.2);
      break;
    }
    case ast::Verb::Throw: {
      std::optional<Landmark> over;
      for (const auto& c : a.clauses) {
        if (c.keyword.text != "over" || !c.value) continue;
        auto* n = std::get_if<ast::Name>(&c.value->node);
        if (!n) continue;
        std::string full;
        for (size_t i = 0; i < n->parts.size(); ++i) full += (i ? "." : "") + n->parts[i].text;
        if (body_->landmark(full) || n->parts.size() > 1) {
          over = expect_landmark(*c.value, f, &target_name, Landmark::Kind::Point);
          break;
        }
      }
      if (!over) {
        if (!diags_.has_errors())
          diags_.error(&f, a.verb_ident.span, "D0503", "`throw` needs a landmark to go over").help("e.g. `throw toga.end.far over shoulder.left`");
        res.ok = false;
        return res;
      }
      target_lm = over;
      // What is wider than two hands cannot be thrown spread: the hands
      // gather it as they lift it (a sari's end, a metre wide, goes over
      // the shoulder gathered to 40 cm; gathered tighter, the cloth next to
      // the bunch tears and tangles).
      constexpr double kTwoHands = 0.4, kBunch = 0.4;
      double extent = 0;
      for (const auto& p : start_pos) extent = std::max(extent, 2 * (p - from).norm());
      const bool gathered = extent > kTwoHands;
      auto path = paths::throw_over(*body_, from, *over, std::max(clearance, 0.08));
      t.waypoints = path.points;
      // The hand turns as it throws: the cloth it holds leaves it towards
      // the rest of the garment before, and back up over the landmark
      // after, with the cloth's face against the body both times (an end
      // held upright behind the back hangs flat on the chest once thrown).
      if (auto r = turn_of_throw(*g, *subject, from, t.waypoints.back(), over->point)) {
        const Eigen::AngleAxisd aa(*r);
        if (aa.angle() > 1e-6) t.turn = aa.axis() * aa.angle();
      }
      if (gathered) {
        // Drawn over top first, as a pass draws an end between the legs: the
        // rest follows in a line 40 cm long, so that over the landmark the
        // bunch lies along the way over it, not upright across it. (A sari's
        // end gathered upright reached 20 cm above and below its path over
        // the shoulder, and the sheet rose outside the left arm instead of
        // across the chest.)
        t.turn = Vec3::Zero();
        const double far = draw_top_first(1.0);
        for (double& d : t.trail) d = far > 0 ? d * kBunch / far : 0.0;
        t.gather_length = std::max(0.1, (t.waypoints.front() - from).norm() - 0.1);
        t.trail_grows = true;
      }
      if (clause(a, "release after pass")) {
        t.release = time_at_fraction(start, start + dur, path.pass_fraction);
        t.release_fade = 0.3;
      }
      hands_free_after = true;
      break;
    }
    case ast::Verb::Fold: {
      // The toga paper's two-step fold: every n-th node of the line is lifted
      // out of the cloth by `lift`, then the whole line is gathered towards its
      // first node (or the one `toward` names), `step` apart, into an accordion.
      auto every = expect_quantity(eval(*clause(a, "every")->value, f), Dimension::none(), "`every`", f);
      if (!every) {
        res.ok = false;
        return res;
      }
      if (*every < 2 || std::abs(*every - std::round(*every)) > 1e-9) {
        diags_.error(&f, clause(a, "every")->value->span, "D0305", "`every` must be a whole number of at least 2");
        res.ok = false;
        return res;
      }
      double lift = 0.10, step = 0.01;
      if (auto* c = clause(a, "lift"); c && c->value) {
        auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`lift`", f);
        if (!q) { res.ok = false; return res; }
        lift = *q;
      }
      if (auto* c = clause(a, "step"); c && c->value) {
        auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`step`", f);
        if (!q) { res.ok = false; return res; }
        step = *q;
      }
      if (subject->nodes.size() < 3) {
        diags_.error(&f, a.subject ? a.subject->span : a.span, "D0401", "a fold needs a line of at least 3 nodes")
            .note(fmt::format("this selection has {}", subject->nodes.size()));
        res.ok = false;
        return res;
      }
      // Order the line from its first node (smallest v: the straight edge) on.
      std::vector<int> line = subject->nodes;
      std::stable_sort(line.begin(), line.end(), [&](int x, int y) {
        Vec2 px = g->pattern->node_uv(static_cast<size_t>(x)), py = g->pattern->node_uv(static_cast<size_t>(y));
        return px.y() != py.y() ? px.y() < py.y() : px.x() < py.x();
      });
      int k_every = static_cast<int>(std::lround(*every));
      Vec3 p0 = g->nominal[static_cast<size_t>(line[0])];
      Vec3 pend = g->nominal[static_cast<size_t>(line.back())];
      Vec3 dir = (pend - p0).norm() > 0 ? Vec3((pend - p0).normalized()) : Vec3::UnitZ();
      Vec3 nrm = surface_normal(*g->pattern, g->nominal, line[0]);
      // The folds gather towards the line's first node (the paper's P_0,C),
      // or, `toward` a landmark, towards the node of the line nearest it:
      // a line hanging down beside the body is then gathered where the
      // hands are, not lifted whole to the height of its top.
      size_t anchor = 0;
      if (auto* c = clause(a, "toward"); c && c->value) {
        std::string toward_name;
        auto lm = expect_landmark(*c->value, f, &toward_name);
        if (!lm) {
          res.ok = false;
          return res;
        }
        double best = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < line.size(); ++k) {
          const double d = (g->nominal[static_cast<size_t>(line[k])] - lm->point).norm();
          if (d < best) best = d, anchor = k;
        }
      }
      const Vec3 p_anchor = g->nominal[static_cast<size_t>(line[anchor])];
      std::map<int, Vec3> lifted, gathered;
      for (size_t k = 0; k < line.size(); ++k) {
        Vec3 p = g->nominal[static_cast<size_t>(line[k])];
        bool moved = k % static_cast<size_t>(k_every) == 0 && k > 0;
        Vec3 lift_off = moved ? Vec3(nrm * lift) : Vec3(Vec3::Zero());
        lifted[line[k]] = p + lift_off;
        gathered[line[k]] = p_anchor + dir * ((static_cast<double>(k) - static_cast<double>(anchor)) * step) + lift_off;
      }
      double t1 = start + dur * 0.4;
      // Step 1: lift.
      sched::Track t_lift = t;
      t_lift.end = t1;
      t_lift.release = sched::kForever;
      Vec3 c_lift = Vec3::Zero();
      for (int nd : subject->nodes) c_lift += lifted[nd];
      c_lift /= static_cast<double>(subject->nodes.size());
      t_lift.waypoints = {c_lift};
      for (int nd : subject->nodes) t_lift.target_offsets.push_back(lifted[nd] - c_lift);
      add_track(t_lift, f, a.span);
      // Step 2: gather.
      t.start = t1 + 1e-6;
      Vec3 c_gather = Vec3::Zero();
      for (int nd : subject->nodes) c_gather += gathered[nd];
      c_gather /= static_cast<double>(subject->nodes.size());
      t.waypoints = {c_gather};
      for (int nd : subject->nodes) t.target_offsets.push_back(gathered[nd] - c_gather);
      t.end = start + dur;
      std::vector<Vec3> final_pos;
      for (int nd : subject->nodes) final_pos.push_back(gathered[nd]);
      add_track(t, f, a.span);
      set_nominal(*subject, final_pos);
      res.end = start + dur;
      res.subject = subject;
      hand_ = subject;
      phases_.push_back({start, res.end, ref(f, a.span)});
      return res;
    }
    case ast::Verb::Pleat: {
      // An accordion of `count` folds, each `depth` deep, made from the cloth
      // next to the subject: its top-edge nodes are brought side by side at
      // the landmark, alternately at the body and `depth` out from it.
      double count = 6, depth = 0.1, spacing = 0.015;
      if (auto* c = clause(a, "count"); c && c->value) {
        auto q = expect_quantity(eval(*c->value, f), Dimension::none(), "`count`", f);
        if (!q) { res.ok = false; return res; }
        if (*q < 1 || *q > 40 || std::abs(*q - std::round(*q)) > 1e-9) {
          diags_.error(&f, c->value->span, "D0305", "`count` must be a whole number from 1 to 40");
          res.ok = false;
          return res;
        }
        count = std::round(*q);
      }
      if (auto* c = clause(a, "depth"); c && c->value) {
        auto q = expect_quantity(eval(*c->value, f), Dimension::length(), "`depth`", f);
        if (!q) { res.ok = false; return res; }
        depth = *q;
      }
      target_lm = landmark_clause("at", Landmark::Kind::Point);
      if (!target_lm) {
        if (clause(a, "at")) { res.ok = false; return res; }
        target_lm = body_->landmark("waist.front");
        target_name = "waist.front";
        if (!target_lm) {
          diags_.error(&f, a.span, "D0503", "`pleat` needs `at LANDMARK` on this body");
          res.ok = false;
          return res;
        }
      }
      // The hold points: along the top edge from the subject's end inwards, `depth` apart.
      const PatternInfo& pat = *g->pattern;
      Vec2 c_uv = Vec2::Zero();
      for (int nd : subject->nodes) c_uv += pat.node_uv(static_cast<size_t>(nd));
      c_uv /= static_cast<double>(subject->nodes.size());
      Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
      for (size_t i = 0; i < pat.node_count(); ++i) {
        lo = lo.cwiseMin(pat.node_uv(i));
        hi = hi.cwiseMax(pat.node_uv(i));
      }
      double dir_u = c_uv.x() < (lo.x() + hi.x()) / 2 ? 1 : -1;
      double u_start = dir_u > 0 ? lo.x() : hi.x();
      int folds = static_cast<int>(count) * 2 + 1;
      std::vector<int> holds;
      for (int k = 0; k < folds; ++k) {
        Vec2 want(u_start + dir_u * k * depth, lo.y());
        int pick = -1;
        double best = 1e300;
        for (size_t i = 0; i < pat.node_count(); ++i) {
          double d = (pat.node_uv(i) - want).norm();
          if (d < best) {
            best = d;
            pick = static_cast<int>(i);
          }
        }
        if (pick >= 0 && std::find(holds.begin(), holds.end(), pick) == holds.end()) holds.push_back(pick);
      }
      Vec3 nrm = target_lm->normal.normalized();
      Vec3 tangent = Vec3::UnitY().cross(nrm);
      if (tangent.norm() < 1e-6) tangent = Vec3::UnitX();
      tangent.normalize();
      // The folds stand out from the cloth already lying on the body there
      // (a dhoti's wrap is 5 cm off the waist at the front), not from the
      // body: from the body, their inner folds were under the wrap and their
      // outer ones over it.
      double stands_off = 0;
      for (const Vec3& p : rest_of(*g, holds)) {
        const Vec3 d = p - target_lm->point;
        const double out = d.dot(nrm);
        if (out > 0 && (d - out * nrm).norm() < 0.5 * static_cast<double>(holds.size()) * spacing + 0.05 &&
            body_->signed_distance(p, nullptr) < kOnTheBody)
          stands_off = std::max(stands_off, out);
      }
      g->pleats_over_cloth = stands_off > 0;
      Vec3 base = target_lm->point + nrm * (stands_off + thick * 2 + 0.01);
      std::vector<Vec3> targets;
      Vec3 cen = Vec3::Zero();
      for (size_t k = 0; k < holds.size(); ++k) {
        Vec3 p = base + tangent * ((static_cast<double>(k) - (holds.size() - 1) / 2.0) * spacing) +
                 nrm * ((k % 2 == 1) ? depth * 0.9 : 0.0);
        targets.push_back(p);
        cen += p;
      }
      cen /= static_cast<double>(targets.size());
      std::vector<int> order(holds.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::sort(order.begin(), order.end(), [&](int x, int y) { return holds[static_cast<size_t>(x)] < holds[static_cast<size_t>(y)]; });
      t.nodes.clear();
      t.target_offsets.clear();
      for (int i : order) {
        t.nodes.push_back(holds[static_cast<size_t>(i)]);
        t.target_offsets.push_back(targets[static_cast<size_t>(i)] - cen);
      }
      t.waypoints = paths::straight(*body_, from, cen, clearance);
      t.end = start + dur;
      add_track(t, f, a.span);
      Selection pleats{g->name, t.nodes};
      std::vector<Vec3> final_pos;
      for (int i : order) final_pos.push_back(targets[static_cast<size_t>(i)]);
      set_nominal(pleats, final_pos);
      res.end = start + dur;
      res.subject = pleats;
      res.landmark = target_lm;
      res.landmark_name = target_name;
      hand_ = pleats;
      phases_.push_back({start, res.end, ref(f, a.span)});
      return res;
    }
    default: break;
  }
  t.end = start + dur;
  if (t.waypoints.empty()) t.waypoints = {from};
  // Where the nodes end up (for planning what follows).
  Vec3 end_c = t.waypoints.back();
  std::vector<Vec3> final_pos;
  if (!t.trail.empty()) {
    const sched::TrackPath path(t, from);
    for (size_t i = 0; i < start_pos.size(); ++i) final_pos.push_back(sched::trail_point(t, path, i, start_pos[i] - from, 1.0));
  } else {
    for (size_t i = 0; i < start_pos.size(); ++i) {
      Vec3 off = t.target_offsets.empty() ? Vec3(start_pos[i] - from) : t.target_offsets[i];
      final_pos.push_back(end_c + off);
    }
  }
  add_track(t, f, a.span);
  if (carried_dy) {
    const double ground = g->setup.material.thickness * 2 + 0.005;
    for (auto& p : g->nominal) p.y() = std::max(ground, p.y() + *carried_dy);
  }
  set_nominal(*subject, final_pos);
  res.end = start + dur;
  res.subject = subject;
  res.landmark = target_lm;
  res.landmark_name = target_name;
  if (hands_free_after) hand_.reset();
  else hand_ = subject;
  phases_.push_back({start, res.end, ref(f, a.span)});
  return res;
}

void Compiler::statement_action(const ast::Statement& st, const SourceFile& f) {
  if (auto* t = std::get_if<ast::Together>(&st.node)) {
    together(*t, f);
    return;
  }
  auto* a = std::get_if<ast::Action>(&st.node);
  if (!a) return;
  ActionContext ctx;
  ctx.start = clock_;
  ctx.file = &f;
  const ast::Action* cur = a;
  while (cur) {
    ActionResult r = action(*cur, ctx);
    if (!r.ok) return;
    bool is_instant = cur->verb == ast::Verb::Place;
    clock_ = is_instant ? r.end : r.end + (cur->verb == ast::Verb::Settle ? 0 : opt_.settle_gap);
    ctx.start = clock_;
    ctx.chain_subject = r.subject;
    ctx.chain_landmark = r.landmark;
    ctx.chain_landmark_name = r.landmark_name;
    ctx.chain_verb = cur->verb;
    cur = cur->then.get();
  }
}

void Compiler::together(const ast::Together& t, const SourceFile& f) {
  double start = clock_, end = clock_;
  for (const auto& st : t.body) {
    auto* a = std::get_if<ast::Action>(&st.node);
    if (!a) continue;
    ActionContext ctx;
    ctx.start = start;
    ctx.file = &f;
    const ast::Action* cur = a;
    while (cur) {
      ActionResult r = action(*cur, ctx);
      if (!r.ok) break;
      end = std::max(end, r.end);
      ctx.start = r.end + opt_.settle_gap;
      ctx.chain_subject = r.subject;
      ctx.chain_landmark = r.landmark;
      ctx.chain_landmark_name = r.landmark_name;
      ctx.chain_verb = cur->verb;
      cur = cur->then.get();
    }
  }
  hand_.reset();  // both hands were busy: what they hold next must be named or is the free end
  clock_ = end + opt_.settle_gap;
}

void Compiler::expect(const ast::ExpectDecl& e, Span span, const SourceFile& f) {
  sched::Expectation x;
  const std::string& k = e.kind.text;
  using K = sched::Expectation::Kind;
  x.kind = k == "covers" ? K::Covers : k == "bare" ? K::Bare : k == "wraps" ? K::Wraps : k == "above" ? K::Above : K::Below;
  x.source = ref(f, span);
  x.text = std::string(f.slice(span));
  if (x.text.rfind("expect ", 0) == 0) x.text = x.text.substr(7);
  if (garments_.empty()) {
    diags_.error(&f, span, "D0504", "`expect` needs a garment to check").help("declare the garment first");
    return;
  }
  x.garment = garments_.front()->name;
  if (e.subject) {
    auto sel = expect_selection(*e.subject, f);
    if (!sel) return;
    x.garment = sel->garment;
    x.subject_nodes = sel->nodes;
  }
  if (x.kind == K::Wraps) {
    if (e.targets.size() != 1) {
      diags_.error(&f, span, "D0208", "`expect wraps` takes one ring, e.g. `expect wraps waist at least 2`");
      return;
    }
    auto ring = expect_landmark(*e.targets[0], f, &x.landmark, Landmark::Kind::Ring);
    if (!ring) return;
    x.target = *ring;
    if (e.at_least) {
      auto q = expect_quantity(eval(*e.at_least, f), Dimension::none(), "`at least`", f);
      if (!q) return;
      x.at_least = static_cast<int>(std::lround(*q));
    }
    expectations_.push_back(x);
    return;
  }
  for (const auto& target : e.targets) {
    sched::Expectation one = x;
    auto lm = expect_landmark(*target, f, &one.landmark);
    if (!lm) continue;
    one.target = *lm;
    if (e.targets.size() > 1) one.text = fmt::format("{} {}", k, one.landmark);
    expectations_.push_back(one);
  }
}

bool Compiler::wrapped_and_tucked(const std::string& garment_name, const std::string& ring) const {
  if (!file_) return false;
  auto names = [](const ast::Expr* e) -> const ast::Name* { return e ? std::get_if<ast::Name>(&e->node) : nullptr; };
  auto matches = [&](const ast::Action& a) {
    const ast::Name* subject = names(a.subject.get());
    if (!subject) return false;
    // Wrapped round the ring and the end tucked in.
    if (a.verb != ast::Verb::Wrap || !a.then || a.then->verb != ast::Verb::Tuck) return false;
    const ast::Clause* around = clause(a, "around");
    const ast::Name* round = names(around ? around->value.get() : nullptr);
    if (!round || round->parts.size() != 1 || round->parts[0].text != ring) return false;
    const std::string& root = subject->parts[0].text;
    if (root == garment_name) return true;
    // A selection declared before this point (`select end = lungi.corner.top_left`).
    if (auto it = symbols_.find(root); it != symbols_.end())
      return it->second.kind == Symbol::Kind::Select && it->second.value.kind == Value::Kind::Selection &&
             it->second.value.selection.garment == garment_name;
    // Or one declared later, read as written: `select end = lungi.node(...)`.
    for (const auto& st : file_->statements)
      if (const auto* sel = std::get_if<ast::SelectDecl>(&st.node); sel && sel->name.text == root && sel->value) {
        const ast::Name* of = names(sel->value.get());
        if (const auto* call = std::get_if<ast::Call>(&sel->value->node)) of = &call->callee;
        return of && !of->parts.empty() && of->parts[0].text == garment_name;
      }
    return false;
  };
  for (const auto& st : file_->statements) {
    if (const auto* a = std::get_if<ast::Action>(&st.node); a && matches(*a)) return true;
    if (const auto* t = std::get_if<ast::Together>(&st.node))
      for (const auto& inner : t->body)
        if (const auto* a = std::get_if<ast::Action>(&inner.node); a && matches(*a)) return true;
  }
  return false;
}

std::optional<sched::Schedule> Compiler::run(const ast::File& file, const SourceFile& source) {
  file_ = &file;
  out_.source_file = source.path();
  setup_body(file, source);
  if (!body_) return std::nullopt;
  for (const auto& st : file.statements) {
    declare(st, source);
    if (std::holds_alternative<ast::Action>(st.node) || std::holds_alternative<ast::Together>(st.node))
      statement_action(st, source);
    else if (auto* e = std::get_if<ast::ExpectDecl>(&st.node))
      expect(*e, st.span, source);
  }
  // `--set` names that matched nothing.
  for (const auto& o : opt_.overrides) {
    if (used_overrides_.count(o.name)) continue;
    std::vector<std::string> params;
    for (const auto& [k, s] : symbols_)
      if (s.kind == Symbol::Kind::Param) params.push_back(k);
    auto& d = diags_.error(nullptr, {}, "D0209", fmt::format("`--set {}`: the script has no parameter `{}`", o.name, o.name));
    if (auto s = did_you_mean(o.name, params); !s.empty()) d.help(s);
    d.note(params.empty() ? std::string("this script declares no parameters")
                          : fmt::format("its parameters are {}", list_names(params)));
  }
  // A file of declarations only (materials, a base to `use`) is fine; a
  // file that acts needs something to act on.
  bool acts = std::any_of(file.statements.begin(), file.statements.end(), [](const ast::Statement& st) {
    return std::holds_alternative<ast::Action>(st.node) || std::holds_alternative<ast::Together>(st.node) ||
           std::holds_alternative<ast::ExpectDecl>(st.node);
  });
  if (garments_.empty() && acts && !diags_.has_errors()) {
    diags_.error(&source, Span{0, 0}, "D0504", "this script drapes nothing: it has no `garment`")
        .help("declare one, e.g. `garment scarf = rectangle(1.6 m, 30 cm)`");
  }
  if (diags_.has_errors()) return std::nullopt;

  // Lower: garments, sorted tracks, phases, expectations, duration.
  for (auto& g : garments_) {
    out_.garments.push_back(g->setup);
  }
  double end = clock_;
  for (const auto& pt : tracks_) {
    end = std::max(end, pt.track.end);
    if (!std::isinf(pt.track.release)) end = std::max(end, pt.track.release + pt.track.release_fade);
  }
  out_.duration = end + opt_.final_settle;
  std::vector<sched::Track> tracks;
  for (auto& pt : tracks_) tracks.push_back(pt.track);
  std::stable_sort(tracks.begin(), tracks.end(), [](const sched::Track& a, const sched::Track& b) {
    if (a.start != b.start) return a.start < b.start;
    if (a.garment != b.garment) return a.garment < b.garment;
    return a.nodes.front() < b.nodes.front();
  });
  for (size_t i = 0; i < tracks.size(); ++i) tracks[i].id = static_cast<int>(i + 1);
  out_.tracks = std::move(tracks);
  std::stable_sort(phases_.begin(), phases_.end(), [](const auto& a, const auto& b) { return a.start < b.start; });
  out_.phases = phases_;
  out_.expectations = expectations_;
  out_.body = body_spec_;
  return std::move(out_);
}

}  // namespace

std::optional<sched::Schedule> Compile(const ast::File& file, const SourceFile& source, BodySource& bodies,
                                       PatternSource& patterns, const CompileOptions& options, Diagnostics& diags) {
  Compiler c(bodies, patterns, options, diags);
  return c.run(file, source);
}

}  // namespace drape::compiler
