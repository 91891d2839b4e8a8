// The schema's task: the tools, the features, what holds the object, its perturbations
// and the target.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <algorithm>
#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

/// features.type: a registered feature, or several joined by '+' (a mixed vector).
Key feature_type(std::string doc) {
  Key k{"type", "string", "", "a registered type, or several joined by '+'", std::move(doc), {}, {}, {}};
  k.read = [](const Reader& r, CellConfig& c) {
    const std::string v = r.text("type", c.features.type);
    const std::vector<std::string> parts = feature_parts(v);
    for (size_t i = 0; i < parts.size(); ++i) {
      if (!feature_registry().has(parts[i]))
        r.fail("type", "one of " + feature_registry().list() + " (registered types), or several joined by '+'",
               r.get("type"));
      if (std::find(parts.begin(), parts.begin() + static_cast<long>(i), parts[i]) !=
          parts.begin() + static_cast<long>(i))
        r.fail("type", "each part once (" + parts[i] + " twice)", r.get("type"));
      if (i > 0 && parts[i] == "points")
        r.fail("type", "points first in a mixed type (e.g. points+moments)", r.get("type"));
    }
    c.features.type = v;
  };
  k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.features.type; };
  return k;
}

namespace {

void add_tools(std::vector<Section>& s) {
  s.push_back(
      {"tools",
       "the tools (the manipulated points)",
       {points(
            "points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.tools.points; }, nullptr, "m",
            "tool points on the rest shape, one per tool (M)"),
        number(
            "max_speed", [](CellConfig& c) -> double& { return c.safety.max_speed; }, 0, SafetyOptions::kHardSpeedCap,
            true, "m/s", "per-tool speed limit (ISO 10218's 0.25 m/s cannot be raised)"),
        number(
            "grasp_radius", [](CellConfig& c) -> double& { return c.tools.grasp_radius; }, 0, INFINITY, false, "m",
            "plant nodes within this of a tool point move with it")},
       {}});
}

void add_features(std::vector<Section>& s) {
  s.push_back(
      {"features",
       "what is servoed",
       {feature_type("the feature (registry); a mixed vector joins several, points first, e.g. points+moments: "
                     "features.points stacked before the descriptor of the selected surface"),
        points(
            "points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.features.points; }, nullptr, "m",
            "feature points on the rest shape (Q; select: points, or the points of a mixed type)"),
        choice(
            "select", [](CellConfig& c) -> std::string& { return c.features.select; }, {"points", "surface"},
            "points: features.points; surface: the plant mesh's contour (2D, in order) or surface (3D) nodes "
            "but the tools' (chapter 5; the target then taught or read from target.file)"),
        integer(
            "count", [](CellConfig& c) -> int& { return c.features.count; }, 0, 1 << 20,
            "select surface: how many, spread evenly (0: all)"),
        integer(
            "harmonics", [](CellConfig& c) -> int& { return c.features.harmonics; }, 0, 64,
            "contour_fourier: the harmonics p_c (dim s = 2 p_c + 3); spherical_fourier: p, in theta"),
        integer(
            "harmonics_phi", [](CellConfig& c) -> int& { return c.features.harmonics_phi; }, 0, 64,
            "spherical_fourier: q, in phi (dim s = 4 (p + 1)(q + 1) - 2 (p + q))"),
        number(
            "polar_margin", [](CellConfig& c) -> double& { return c.features.polar_margin; }, 0, 45, false, "deg",
            "spherical_fourier, select surface: leave out the nodes within this angle of the polar axis through "
            "the selection's rest centroid, where the azimuth is undefined (a symmetric object has nodes on it)")},
       {}});
}

void add_fixed(std::vector<Section>& s) {
  Key box{"box",
          "[[min x, y, z], [max x, y, z]]",
          "m",
          "min <= max",
          "nodes inside this box never move, in plant and model",
          {},
          {},
          {}};
  box.read = [](const Reader& r, CellConfig& c) {
    if (r.written_null("box")) c.fixed.box = Eigen::Matrix3Xd();  // null: no box
    if (!r.has("box")) return;
    const Eigen::Matrix3Xd b = r.points("box", Eigen::Matrix3Xd(), 2);
    if ((b.col(1).array() < b.col(0).array()).any())
      r.fail("box", "[[min x, y, z], [max x, y, z]] with min <= max", r.get("box"));
    c.fixed.box = b;
  };
  box.emit = [](YAML::Emitter& e, const CellConfig& c) { emit_points(e, c.fixed.box); };
  box.present = [](const CellConfig& c) { return c.fixed.box.cols() == 2; };
  Key boxes{
      "boxes", "list of [[min x, y, z], [max x, y, z]]", "m", "min <= max", "more boxes whose nodes never move", {}, {},
      {}};
  boxes.read = [](const Reader& r, CellConfig& c) {
    if (r.written_null("boxes")) c.fixed.boxes.clear();  // null: no boxes
    if (!r.has("boxes")) return;
    const YAML::Node list = r.get("boxes");
    if (!list.IsSequence()) r.fail("boxes", "a list of [[min x, y, z], [max x, y, z]]", list);
    c.fixed.boxes.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      YAML::Node one;
      one["box"] = list[i];
      const Reader br(one, r.join("boxes[" + std::to_string(i) + "]"), r.source());
      const Eigen::Matrix3Xd b = br.points("box", Eigen::Matrix3Xd(), 2);
      if ((b.col(1).array() < b.col(0).array()).any())
        r.fail("boxes[" + std::to_string(i) + "]", "[[min x, y, z], [max x, y, z]] with min <= max", list[i]);
      c.fixed.boxes.push_back(b);
    }
  };
  boxes.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const Eigen::Matrix3Xd& b : c.fixed.boxes) emit_points(e, b);
    e << YAML::EndSeq;
  };
  boxes.present = [](const CellConfig& c) { return !c.fixed.boxes.empty(); };
  Key pts = points(
      "points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.fixed.points; }, nullptr, "m",
      "points whose nearest node (in plant and model) never moves");
  pts.present = [](const CellConfig& c) { return c.fixed.points.cols() > 0; };
  s.push_back({"fixed", "the object held (the thesis's one-side support, Table 4.1)", {box, boxes, pts}, {}});
}

void add_perturbations(std::vector<Section>& s) {
  Key list{"",
           "list of {point, amplitude, period, until, start}",
           "m, m, s, s, s",
           "",
           "points moved as x0 + amplitude sin(2 pi (t - start) / period) from `start` (default 0) until "
           "`until`, then released (Figs. 3.20-3.21; a push by hand, Figs. 4.13-4.14: until = start + period / 2)",
           {},
           {},
           {}};
  list.read = [](const Reader& r, CellConfig& c) {
    if (!r.node().IsDefined() || r.node().IsNull()) return;
    if (!r.node().IsSequence()) r.fail("", "a list of {point, amplitude, period, until, start}", r.node());
    c.perturbations.clear();
    for (size_t i = 0; i < r.node().size(); ++i) {
      const Reader p(r.node()[i], r.join("") + "[" + std::to_string(i) + "]", r.source());
      p.only({"point", "amplitude", "period", "until", "start"});
      Perturbation q;
      if (!p.has("point")) p.fail("point", "[x, y, z]", p.get("point"));
      q.point = p.vec3("point", q.point);
      q.amplitude = p.vec3("amplitude", q.amplitude);
      q.period = p.number("period", q.period, 0, INFINITY, true);
      q.until = p.number("until", q.until, 0);
      q.start = p.number("start", q.start, 0);
      if (q.start >= q.until)
        p.fail("start", "a time before until (" + std::to_string(q.until) + " s)", p.get("start"));
      c.perturbations.push_back(q);
    }
  };
  list.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const Perturbation& p : c.perturbations) {
      e << YAML::BeginMap << YAML::Key << "point" << YAML::Value;
      emit_vec3(e, p.point);
      e << YAML::Key << "amplitude" << YAML::Value;
      emit_vec3(e, p.amplitude);
      e << YAML::Key << "period" << YAML::Value << p.period << YAML::Key << "until" << YAML::Value << p.until;
      if (p.start > 0) e << YAML::Key << "start" << YAML::Value << p.start;
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  list.present = [](const CellConfig& c) { return !c.perturbations.empty(); };
  s.push_back({"perturbations", "perturbation points (a list, not a mapping)", {list}, {}});
}

/// target.offsets or target.positions: the feature points' values, read in their mode.
Key target_values(const std::string& name, const std::string& mode, const char* doc) {
  Key k = points(
      name, [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.target.values; }, &num_points, "m", doc);
  const auto read = k.read;
  k.read = [read, name, mode](const Reader& r, CellConfig& c) {
    if (c.target.mode != mode) return;
    if (c.features.select == "surface")
      r.fail("mode", "teach or file (features.select: surface picks the points when the cell is built)", r.get("mode"));
    const bool defaulted = mode == "offset" && c.target.values.cols() == num_points(c);  // the defaults' offsets
    if (!r.has(name.c_str()) && !defaulted)
      r.fail(name, std::to_string(num_points(c)) + " " + name, r.get(name.c_str()));
    read(r, c);
  };
  k.present = [mode](const CellConfig& c) { return c.target.mode == mode; };
  return k;
}

/// target.motions: the scripted tool motions of mode teach.
Key target_motions() {
  Key mot{"motions",
          "list of {duration, velocities}",
          "s, m/s",
          "",
          "mode teach: tool motions applied to the plant before it settles and the features are recorded (3.2.3.1)",
          {},
          {},
          {}};
  mot.read = [](const Reader& r, CellConfig& c) {
    if (c.target.mode != "teach") return;
    const YAML::Node list = r.get("motions");
    if (!list.IsSequence() || list.size() == 0) r.fail("motions", "a non-empty list of {duration, velocities}", list);
    c.target.motions.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      const Reader m(list[i], r.join("motions[" + std::to_string(i) + "]"), r.source());
      m.only({"duration", "velocities"});
      ToolMotion tm;
      tm.duration = m.number("duration", 1.0, 0, INFINITY, true);
      if (!m.has("velocities"))
        m.fail("velocities", std::to_string(num_tools(c)) + " tool velocities [vx, vy, vz]", m.get("velocities"));
      tm.velocities = m.points("velocities", Eigen::Matrix3Xd(), num_tools(c));
      c.target.motions.push_back(tm);
    }
  };
  mot.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const ToolMotion& m : c.target.motions) {
      e << YAML::BeginMap << YAML::Key << "duration" << YAML::Value << m.duration << YAML::Key << "velocities"
        << YAML::Value;
      emit_points(e, m.velocities);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  mot.present = [](const CellConfig& c) { return c.target.mode == "teach"; };
  return mot;
}

void add_target(std::vector<Section>& s) {
  Section t{"target", "the wanted configuration", {}, {}};
  t.keys.push_back(choice(
      "mode", [](CellConfig& c) -> std::string& { return c.target.mode; }, {"offset", "positions", "teach", "file"},
      "how the target is given"));
  t.keys.push_back(
      target_values("offsets", "offset", "mode offset: displacement of each feature point from its rest position"));
  t.keys.push_back(target_values("positions", "positions", "mode positions: the target of each feature point"));
  const Key mot = target_motions();
  t.keys.push_back(mot);
  const auto teach_only = [&](Key k) {  // read and written in mode teach only
    k.present = mot.present;
    k.read = [read = k.read](const Reader& r, CellConfig& c) {
      if (c.target.mode == "teach") read(r, c);
    };
    t.keys.push_back(k);
  };
  teach_only(number(
      "settle", [](CellConfig& c) -> double& { return c.target.settle; }, 0, INFINITY, false, "s",
      "mode teach: settling time before recording"));
  teach_only(number(
      "min_displacement", [](CellConfig& c) -> double& { return c.target.min_displacement; }, 0, INFINITY, false, "m",
      "mode teach: while the farthest feature moves less than this, the motions are scaled up (4x at most) and "
      "taught again (0: as given)"));
  Key file = path_key(
      "file", [](CellConfig& c) -> std::string& { return c.target.file; }, PathKind::kFile,
      "mode file: the desired shape, a points file (x y z per line: the feature points in order, "
      "as msmpy shape writes them) or a TetGen .node file of the whole plant mesh (the feature "
      "nodes read from it)",
      [](const CellConfig& c) { return c.target.mode == "file"; });
  const auto read_path = file.read;
  file.read = [read_path](const Reader& r, CellConfig& c) {
    if (c.target.mode == "file" && r.text("file", "").empty())
      r.fail("file", "the path of the desired shape's points (mode file)", r.get("file"));
    read_path(r, c);
  };
  file.present = [](const CellConfig& c) { return c.target.mode == "file"; };
  t.keys.push_back(file);
  s.push_back(t);
}

}  // namespace

void add_task_sections(std::vector<Section>& s) {
  add_tools(s);
  add_features(s);
  add_fixed(s);
  add_perturbations(s);
  add_target(s);
}

}  // namespace detail
}  // namespace msm
