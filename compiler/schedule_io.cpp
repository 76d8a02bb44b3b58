#include "compiler/schedule_io.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace drape::sched {

namespace {

std::string num(double v, int precision = 3) {
  if (std::isinf(v)) return v > 0 ? "never" : "-inf";
  std::string s = fmt::format("{:.{}f}", v, precision);
  if (s == "-0.000" || s == "-0.00" || s == "-0.0") s = s.substr(1);
  return s;
}

std::string vec(const Vec3& p) { return fmt::format("({}, {}, {})", num(p.x()), num(p.y()), num(p.z())); }

std::string color_hex(const Color& c) {
  auto b = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 1.0) * 255)); };
  return fmt::format("#{:02x}{:02x}{:02x}", b(c.r), b(c.g), b(c.b));
}

const char* kind_name(TrackKind k) { return k == TrackKind::Drive ? "drive" : "tuck"; }

const char* expect_name(Expectation::Kind k) {
  switch (k) {
    case Expectation::Kind::Covers: return "covers";
    case Expectation::Kind::Bare: return "bare";
    case Expectation::Kind::Wraps: return "wraps";
    case Expectation::Kind::Above: return "above";
    case Expectation::Kind::Below: return "below";
  }
  return "?";
}

std::string source(const SourceRef& s) { return fmt::format("{}:{}:{}", s.file, s.line, s.column); }

}  // namespace

std::string to_text(const Schedule& s) {
  std::string out = "drape schedule 1\n";
  out += fmt::format("style {} \"{}\"\n", s.style.empty() ? "-" : s.style, s.title);
  out += fmt::format("body {} {}", s.body.kind, s.body.name);
  for (const auto& [k, v] : s.body.params) out += fmt::format(" {}={}", k, num(v, 4));
  out += "\n";
  for (const auto& g : s.garments) {
    out += fmt::format("garment {} = {}(", g.name, g.pattern.constructor);
    bool first = true;
    for (const auto& [k, v] : g.pattern.args) {
      out += fmt::format("{}{}={}", first ? "" : ", ", k, num(v, 4));
      first = false;
    }
    out += fmt::format(")\n  nodes {}\n", g.initial_positions.size());
    const auto& m = g.material;
    out += fmt::format(
        "  material {} density={} stretch_warp={} stretch_weft={} shear={} bending={} strain_limit={} "
        "friction={} damping={} thickness={}\n",
        m.name, num(m.density, 4), fmt::format("{:.4g}", m.stretch_warp), fmt::format("{:.4g}", m.stretch_weft),
        fmt::format("{:.4g}", m.shear), fmt::format("{:.4g}", m.bending), num(m.strain_limit, 4), num(m.friction, 3),
        num(m.damping, 3), num(m.thickness, 4));
    out += fmt::format("  color {}\n", color_hex(g.color));
    for (const auto& b : g.bands) {
      out += fmt::format("  band {} u=[{}, {}] v=[{}, {}] color {}\n", b.name, num(std::max(b.u_min, -1e3)),
                         num(std::min(b.u_max, 1e3)), num(std::max(b.v_min, -1e3)), num(std::min(b.v_max, 1e3)),
                         color_hex(b.color));
    }
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const auto& p : g.initial_positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (g.initial_positions.empty()) lo = hi = Vec3::Zero();
    out += fmt::format("  placement {} within {} .. {}\n", g.placement, vec(lo), vec(hi));
  }
  for (const auto& t : s.tracks) {
    out += fmt::format("track {} {} {} {} nodes {} [{}]\n", t.id, t.verb, kind_name(t.kind), t.garment,
                       t.nodes.size(), format_nodes(t.nodes));
    out += fmt::format("  time {} s -> {} s, hold until {}{}, fade {} s\n", num(t.start), num(t.end),
                       num(t.release), std::isinf(t.release) ? "" : " s", num(t.release_fade));
    out += fmt::format("  path {}{}", t.from_current ? "from current" : "from", t.keep_shape ? ", keeping shape" : "");
    out += "\n";
    for (const auto& w : t.waypoints) out += fmt::format("    {}\n", vec(w));
    if (t.turn.norm() > 0) {
      const double angle = t.turn.norm();
      out += fmt::format("  turn {} deg about {}\n", num(angle * 180 / std::numbers::pi), vec(t.turn / angle));
    }
    if (t.lay) {
      const Lay& l = *t.lay;
      out += fmt::format("  lay {} m round {} radii {} x {} from {} deg {}, {} m a turn, opening {} deg\n", num(l.length),
                         vec(l.centre), num(l.rx), num(l.rz), num(l.start_angle * 180 / std::numbers::pi),
                         l.direction > 0 ? "on" : "back", num(l.gap), num(l.opening * 180 / std::numbers::pi));
      if (l.lean.norm() > 0) out += fmt::format("    leaning {} for each metre down\n", vec(l.lean));
      if (!l.fit.empty()) {
        out += "    fitted";
        for (const auto& r : l.fit) out += fmt::format(" {}:{}:{}", num(r.depth), num(r.scale), num(r.fall));
        out += " (depth m: scale: fall m)\n";
      }
      double far = 0, deep = 0;
      for (double d : l.distance) far = std::max(far, d);
      for (double d : l.drop) deep = std::max(deep, d);
      out += fmt::format("    {} nodes up to {} m along, {} m down\n", l.distance.size(), num(far), num(deep));
    }
    if (!t.target_offsets.empty()) {
      out += fmt::format("  reshape {} nodes, offsets", t.target_offsets.size());
      for (size_t i = 0; i < t.target_offsets.size(); ++i) {
        out += (i % 4 == 0) ? "\n    " : " ";
        out += vec(t.target_offsets[i]);
      }
      out += "\n";
    }
    if (!t.trail.empty()) {
      double behind = 0;
      for (double d : t.trail) behind = std::max(behind, d);
      out += fmt::format("  trail {} nodes up to {} m behind the lead, gathered over {} m{}\n", t.trail.size(), num(behind),
                         num(t.gather_length), t.trail_grows ? ", drawn out as it gathers" : "");
    }
    out += fmt::format("  from {} \"{}\"\n", source(t.source), t.source.text);
  }
  for (const auto& e : s.expectations) {
    out += fmt::format("expect {} {}", expect_name(e.kind), e.landmark);
    if (e.kind == Expectation::Kind::Wraps) out += fmt::format(" at least {}", e.at_least);
    if (!e.subject_nodes.empty()) out += fmt::format(" for {} nodes [{}]", e.subject_nodes.size(), format_nodes(e.subject_nodes));
    out += fmt::format(" at {}\n  from {} \"{}\"\n", vec(e.target.point), source(e.source), e.text);
  }
  out += fmt::format("duration {} s\n", num(s.duration));
  return out;
}

namespace {

nlohmann::json vec_json(const Vec3& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); }

Vec3 json_vec(const nlohmann::json& j) { return Vec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()); }

nlohmann::json source_json(const SourceRef& s) {
  return {{"file", s.file}, {"line", s.line}, {"column", s.column}, {"text", s.text}};
}

SourceRef json_source(const nlohmann::json& j) {
  SourceRef s;
  s.file = j.value("file", "");
  s.line = j.value("line", 0);
  s.column = j.value("column", 0);
  s.text = j.value("text", "");
  return s;
}

nlohmann::json color_json(const Color& c) { return nlohmann::json::array({c.r, c.g, c.b}); }
Color json_color(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

double json_time(const nlohmann::json& j) { return j.is_null() ? kForever : j.get<double>(); }
nlohmann::json time_json(double t) { return std::isinf(t) ? nlohmann::json(nullptr) : nlohmann::json(t); }

}  // namespace

nlohmann::json to_json(const Schedule& s) {
  nlohmann::json j;
  j["format"] = "drape-schedule";
  j["version"] = 1;
  j["style"] = s.style;
  j["title"] = s.title;
  j["source_file"] = s.source_file;
  j["body"] = {{"kind", s.body.kind}, {"name", s.body.name}, {"params", s.body.params}};
  j["duration"] = s.duration;
  for (const auto& g : s.garments) {
    nlohmann::json gj;
    gj["name"] = g.name;
    gj["pattern"] = {{"constructor", g.pattern.constructor}, {"args", g.pattern.args}};
    const auto& m = g.material;
    gj["material"] = {{"name", m.name},         {"density", m.density},   {"stretch_warp", m.stretch_warp},
                      {"stretch_weft", m.stretch_weft}, {"shear", m.shear}, {"bending", m.bending},
                      {"strain_limit", m.strain_limit}, {"friction", m.friction}, {"damping", m.damping},
                      {"thickness", m.thickness}};
    gj["color"] = color_json(g.color);
    gj["bands"] = nlohmann::json::array();
    for (const auto& b : g.bands) {
      gj["bands"].push_back({{"name", b.name}, {"u_min", b.u_min}, {"u_max", b.u_max}, {"v_min", b.v_min},
                             {"v_max", b.v_max}, {"color", color_json(b.color)}});
    }
    gj["placement"] = g.placement;
    auto& pos = gj["initial_positions"] = nlohmann::json::array();
    for (const auto& p : g.initial_positions) pos.push_back(vec_json(p));
    j["garments"].push_back(gj);
  }
  j["tracks"] = nlohmann::json::array();
  for (const auto& t : s.tracks) {
    nlohmann::json tj;
    tj["id"] = t.id;
    tj["verb"] = t.verb;
    tj["kind"] = kind_name(t.kind);
    tj["garment"] = t.garment;
    tj["nodes"] = t.nodes;
    tj["start"] = t.start;
    tj["end"] = t.end;
    tj["release"] = time_json(t.release);
    tj["release_fade"] = t.release_fade;
    tj["from_current"] = t.from_current;
    tj["keep_shape"] = t.keep_shape;
    for (const auto& w : t.waypoints) tj["waypoints"].push_back(vec_json(w));
    for (const auto& w : t.target_offsets) tj["target_offsets"].push_back(vec_json(w));
    if (!t.trail.empty()) {
      tj["trail"] = t.trail;
      tj["gather_length"] = t.gather_length;
      if (t.trail_grows) tj["trail_grows"] = true;
    }
    if (t.turn.norm() > 0) tj["turn"] = vec_json(t.turn);
    if (t.lay) {
      const Lay& l = *t.lay;
      tj["lay"] = {{"centre", vec_json(l.centre)}, {"rx", l.rx},       {"rz", l.rz},
                   {"start_angle", l.start_angle}, {"direction", l.direction}, {"opening", l.opening},
                   {"gap", l.gap},                 {"length", l.length},       {"distance", l.distance},
                   {"drop", l.drop}};
      if (l.lean.norm() > 0) tj["lay"]["lean"] = vec_json(l.lean);
      if (!l.fit.empty()) {
        auto fit = nlohmann::json::array();
        for (const auto& r : l.fit) fit.push_back({r.depth, r.scale, r.fall});
        tj["lay"]["fit"] = fit;
      }
    }
    tj["source"] = source_json(t.source);
    j["tracks"].push_back(tj);
  }
  j["phases"] = nlohmann::json::array();
  for (const auto& p : s.phases) {
    nlohmann::json pj = {{"start", p.start}, {"end", p.end}, {"source", source_json(p.source)}};
    if (p.settling) pj["settling"] = true;
    j["phases"].push_back(pj);
  }
  j["expectations"] = nlohmann::json::array();
  for (const auto& e : s.expectations) {
    nlohmann::json ej{{"kind", expect_name(e.kind)}, {"text", e.text},         {"garment", e.garment},
                      {"subject_nodes", e.subject_nodes}, {"landmark", e.landmark}, {"at_least", e.at_least},
                      {"source", source_json(e.source)}};
    const auto& lm = e.target;
    ej["target"] = {{"kind", static_cast<int>(lm.kind)},
                    {"point", vec_json(lm.point)},
                    {"normal", vec_json(lm.normal)},
                    {"ring_center", vec_json(lm.ring_center)},
                    {"ring_axis", vec_json(lm.ring_axis)},
                    {"ring_radius_x", lm.ring_radius_x},
                    {"ring_radius_z", lm.ring_radius_z}};
    j["expectations"].push_back(ej);
  }
  return j;
}

std::optional<Schedule> from_json(const nlohmann::json& j, std::string* error) {
  try {
    if (j.value("format", "") != "drape-schedule") {
      if (error) *error = "not a drape schedule (missing \"format\": \"drape-schedule\")";
      return std::nullopt;
    }
    Schedule s;
    s.style = j.value("style", "");
    s.title = j.value("title", "");
    s.source_file = j.value("source_file", "");
    s.body.kind = j.at("body").at("kind").get<std::string>();
    s.body.name = j.at("body").at("name").get<std::string>();
    s.body.params = j.at("body").value("params", std::map<std::string, double>{});
    s.duration = j.at("duration").get<double>();
    for (const auto& gj : j.at("garments")) {
      Garment g;
      g.name = gj.at("name").get<std::string>();
      g.pattern.constructor = gj.at("pattern").at("constructor").get<std::string>();
      g.pattern.args = gj.at("pattern").at("args").get<std::map<std::string, double>>();
      const auto& mj = gj.at("material");
      g.material.name = mj.value("name", "default");
      g.material.density = mj.at("density").get<double>();
      g.material.stretch_warp = mj.at("stretch_warp").get<double>();
      g.material.stretch_weft = mj.at("stretch_weft").get<double>();
      g.material.shear = mj.at("shear").get<double>();
      g.material.bending = mj.at("bending").get<double>();
      g.material.strain_limit = mj.at("strain_limit").get<double>();
      g.material.friction = mj.at("friction").get<double>();
      g.material.damping = mj.at("damping").get<double>();
      g.material.thickness = mj.at("thickness").get<double>();
      g.color = json_color(gj.at("color"));
      for (const auto& bj : gj.value("bands", nlohmann::json::array())) {
        Band b;
        b.name = bj.value("name", "");
        b.u_min = bj.at("u_min").get<double>();
        b.u_max = bj.at("u_max").get<double>();
        b.v_min = bj.at("v_min").get<double>();
        b.v_max = bj.at("v_max").get<double>();
        b.color = json_color(bj.at("color"));
        g.bands.push_back(b);
      }
      g.placement = gj.value("placement", "");
      for (const auto& p : gj.at("initial_positions")) g.initial_positions.push_back(json_vec(p));
      s.garments.push_back(std::move(g));
    }
    for (const auto& tj : j.at("tracks")) {
      Track t;
      t.id = tj.at("id").get<int>();
      t.verb = tj.value("verb", "");
      t.kind = tj.at("kind").get<std::string>() == "tuck" ? TrackKind::Tuck : TrackKind::Drive;
      t.garment = tj.at("garment").get<std::string>();
      t.nodes = tj.at("nodes").get<std::vector<int>>();
      t.start = tj.at("start").get<double>();
      t.end = tj.at("end").get<double>();
      t.release = json_time(tj.at("release"));
      t.release_fade = tj.at("release_fade").get<double>();
      t.from_current = tj.at("from_current").get<bool>();
      t.keep_shape = tj.at("keep_shape").get<bool>();
      if (tj.contains("waypoints"))
        for (const auto& w : tj.at("waypoints")) t.waypoints.push_back(json_vec(w));
      if (tj.contains("target_offsets"))
        for (const auto& w : tj.at("target_offsets")) t.target_offsets.push_back(json_vec(w));
      if (tj.contains("trail")) {
        t.trail = tj.at("trail").get<std::vector<double>>();
        t.gather_length = tj.value("gather_length", 0.0);
        t.trail_grows = tj.value("trail_grows", false);
        if (t.trail.size() != t.nodes.size())
          throw std::runtime_error(
              fmt::format("track {}: its trail has {} distances for {} nodes", t.id, t.trail.size(), t.nodes.size()));
      }
      if (tj.contains("turn")) t.turn = json_vec(tj.at("turn"));
      if (tj.contains("lay")) {
        const auto& lj = tj.at("lay");
        Lay l;
        l.centre = json_vec(lj.at("centre"));
        l.rx = lj.at("rx").get<double>();
        l.rz = lj.at("rz").get<double>();
        l.start_angle = lj.at("start_angle").get<double>();
        l.direction = lj.at("direction").get<double>();
        l.opening = lj.at("opening").get<double>();
        l.gap = lj.at("gap").get<double>();
        l.length = lj.at("length").get<double>();
        l.distance = lj.at("distance").get<std::vector<double>>();
        l.drop = lj.at("drop").get<std::vector<double>>();
        if (lj.contains("lean")) l.lean = json_vec(lj.at("lean"));
        if (lj.contains("fit")) {
          for (const auto& r : lj.at("fit")) {
            const auto row = r.get<std::vector<double>>();
            if (row.size() != 3) throw std::runtime_error(fmt::format("track {}: a row of its lay's fit has {} numbers, not 3", t.id, row.size()));
            if (!(row[1] > 0) || !(row[2] >= 0) || !std::isfinite(row[0] + row[1] + row[2]))
              throw std::runtime_error(fmt::format("track {}: a row of its lay's fit has scale {} and fall {}", t.id, row[1], row[2]));
            if (!l.fit.empty() && !(row[0] > l.fit.back().depth))
              throw std::runtime_error(fmt::format("track {}: its lay's fit is not in order of depth", t.id));
            l.fit.push_back(BandRow{row[0], row[1], row[2]});
          }
        }
        if (l.distance.size() != t.nodes.size() || l.drop.size() != t.nodes.size())
          throw std::runtime_error(fmt::format("track {}: its lay has {} distances and {} drops for {} nodes", t.id,
                                               l.distance.size(), l.drop.size(), t.nodes.size()));
        t.lay = std::move(l);
      }
      t.source = json_source(tj.at("source"));
      s.tracks.push_back(std::move(t));
    }
    for (const auto& pj : j.value("phases", nlohmann::json::array())) {
      s.phases.push_back({pj.at("start").get<double>(), pj.at("end").get<double>(), json_source(pj.at("source")),
                          pj.value("settling", false)});
    }
    for (const auto& ej : j.value("expectations", nlohmann::json::array())) {
      Expectation e;
      std::string k = ej.at("kind").get<std::string>();
      e.kind = k == "covers" ? Expectation::Kind::Covers
               : k == "bare" ? Expectation::Kind::Bare
               : k == "wraps" ? Expectation::Kind::Wraps
               : k == "above" ? Expectation::Kind::Above
                              : Expectation::Kind::Below;
      e.text = ej.value("text", "");
      e.garment = ej.value("garment", "");
      e.subject_nodes = ej.value("subject_nodes", std::vector<int>{});
      e.landmark = ej.value("landmark", "");
      e.at_least = ej.value("at_least", 1);
      e.source = json_source(ej.at("source"));
      const auto& lj = ej.at("target");
      e.target.kind = static_cast<Landmark::Kind>(lj.at("kind").get<int>());
      e.target.point = json_vec(lj.at("point"));
      e.target.normal = json_vec(lj.at("normal"));
      e.target.ring_center = json_vec(lj.at("ring_center"));
      e.target.ring_axis = json_vec(lj.at("ring_axis"));
      e.target.ring_radius_x = lj.at("ring_radius_x").get<double>();
      e.target.ring_radius_z = lj.at("ring_radius_z").get<double>();
      s.expectations.push_back(std::move(e));
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    if (error) *error = fmt::format("malformed schedule JSON: {}", e.what());
    return std::nullopt;
  } catch (const std::runtime_error& e) {
    if (error) *error = fmt::format("malformed schedule JSON: {}", e.what());
    return std::nullopt;
  }
}

}  // namespace drape::sched
