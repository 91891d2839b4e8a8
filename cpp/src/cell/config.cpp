// The cell's YAML schema (yaml-cpp): parsing with key-path errors, emitting, building.
#include "msm/cell/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "msm/core/check.hpp"

namespace msm {

CellConfig CellConfig::thesis_default() {
  // The same scenario as examples/default.yaml (test Config.ThesisDefaultIsTheDefaultExample).
  CellConfig c;
  c.scenario = "fig3_8_dense_plant_sparse_model";
  c.plant.nodes = 7710;
  c.plant.params = ModelParams::thesis_dense();
  c.plant.params.dt = 0;  // automatic sub-step
  c.model.nodes = 1542;
  c.model.params = ModelParams::thesis_sparse();
  const double top = 0.0625;
  c.tools.resize(3, 3);
  c.tools << 0.03, 0.095, 0.0625, 0.03, 0.03, 0.095, top, top, top;
  c.grasp_radius = 0.006;
  c.features.resize(3, 3);
  c.features << 0.04, 0.085, 0.0625, 0.045, 0.045, 0.08, top, top, top;
  c.target.mode = "offset";
  c.target.values.resize(3, 3);
  c.target.values << -0.005, 0.005, 0.0, 0.0, 0.0, 0.005, 0.008, 0.008, 0.008;
  c.sensor.noise = NoiseType::kUniform;
  c.sensor.amplitude = 0.4e-3;
  c.run.duration = 20.0;
  c.run.log_nodes_every = 33;
  return c;
}

namespace {

std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// A view of one mapping of the config with its key path, for errors that name the key.
class Reader {
 public:
  Reader(YAML::Node node, std::string path, const std::string& source)
      : node_(std::move(node)), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const YAML::Node& got) const {
    throw std::invalid_argument("config '" + source_ + "': " + join(key) + ": expected " + expected + ", got '" +
                                show(got) + "'");
  }
  std::string join(const std::string& key) const { return path_.empty() ? key : key.empty() ? path_ : path_ + "." + key; }
  /// The value at `key`; a null node if absent (yaml-cpp's missing-key nodes are invalid
  /// and throw on use, so they never leave here).
  YAML::Node get(const char* key) const {
    if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node();
    const YAML::Node v = static_cast<const YAML::Node&>(node_)[key];
    return v.IsDefined() ? v : YAML::Node();
  }
  bool has(const char* key) const { return !get(key).IsNull(); }

  /// Unknown keys are errors: a misspelt key must not silently fall back to a default.
  void only(std::initializer_list<const char*> keys) const {
    if (!node_.IsDefined() || node_.IsNull()) return;
    if (!node_.IsMap()) fail("", "a mapping", node_);
    const std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) {
        std::string list;
        for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
        throw std::invalid_argument("config '" + source_ + "': " + join(k) + ": unknown key (expected one of: " +
                                    list + ")");
      }
    }
  }
  Reader child(const char* key) const { return Reader(get(key), join(key), source_); }

  double number(const char* key, double def, double lo = -INFINITY, double hi = INFINITY, bool open_lo = false) const {
    if (!has(key)) return def;
    double v;
    try {
      v = get(key).as<double>();
    } catch (const YAML::Exception&) {
      fail(key, range_text(lo, hi, open_lo), get(key));
    }
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) fail(key, range_text(lo, hi, open_lo), get(key));
    return v;
  }
  int integer(const char* key, int def, int lo, int hi = 1 << 30) const {
    if (!has(key)) return def;
    int v;
    try {
      v = get(key).as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", get(key));
    }
    if (v < lo || v > hi) fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", get(key));
    return v;
  }
  bool boolean(const char* key, bool def) const {
    if (!has(key)) return def;
    try {
      return get(key).as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "true or false", get(key));
    }
  }
  std::string choice(const char* key, const std::string& def, std::initializer_list<const char*> options) const {
    if (!has(key)) return def;
    std::string v;
    std::string list;
    for (const char* o : options) list += (list.empty() ? "" : " | ") + std::string(o);
    try {
      v = get(key).as<std::string>();
    } catch (const YAML::Exception&) {
      fail(key, "one of " + list, get(key));
    }
    if (std::find_if(options.begin(), options.end(), [&](const char* o) { return v == o; }) == options.end())
      fail(key, "one of " + list, get(key));
    return v;
  }
  std::string text(const char* key, const std::string& def) const {
    if (!has(key)) return def;
    try {
      return get(key).as<std::string>();
    } catch (const YAML::Exception&) {
      fail(key, "a string", get(key));
    }
  }
  Eigen::Vector3d vec3(const char* key, const Eigen::Vector3d& def) const {
    if (!has(key)) return def;
    return vec3_of(get(key), join(key));
  }
  /// A number k (isotropic) or a list of three (kx, ky, kz).
  Eigen::Vector3d scalar_or_vec3(const char* key, const Eigen::Vector3d& def) const {
    if (!has(key)) return def;
    if (get(key).IsScalar()) {
      const double v = number(key, 0, 0, INFINITY, true);
      return Eigen::Vector3d::Constant(v);
    }
    const Eigen::Vector3d v = vec3_of(get(key), join(key));
    if ((v.array() <= 0).any()) fail(key, "numbers > 0", get(key));
    return v;
  }
  /// A list of points [[x, y, z], ...] as 3 x K.
  Eigen::Matrix3Xd points(const char* key, const Eigen::Matrix3Xd& def, int expected = -1) const {
    if (!has(key)) return def;
    const YAML::Node n = get(key);
    if (!n.IsSequence() || n.size() == 0) fail(key, "a non-empty list of [x, y, z]", n);
    if (expected >= 0 && static_cast<int>(n.size()) != expected)
      fail(key, "a list of " + std::to_string(expected) + " [x, y, z] (one per " + (expected ? "point" : "") + ")", n);
    Eigen::Matrix3Xd m(3, n.size());
    for (size_t i = 0; i < n.size(); ++i) m.col(i) = vec3_of(n[i], join(key) + "[" + std::to_string(i) + "]");
    return m;
  }
  Eigen::Vector3d vec3_of(const YAML::Node& n, const std::string& where) const {
    Eigen::Vector3d v;
    bool ok = n.IsSequence() && n.size() == 3;
    for (int a = 0; ok && a < 3; ++a) {
      try {
        v[a] = n[a].as<double>();
        ok = std::isfinite(v[a]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw std::invalid_argument("config '" + source_ + "': " + where + ": expected [x, y, z] (numbers), got '" +
                                  show(n) + "'");
    return v;
  }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }

 private:
  static std::string range_text(double lo, double hi, bool open_lo) {
    std::ostringstream os;
    os << "a number";
    if (std::isfinite(lo)) os << (open_lo ? " > " : " >= ") << lo;
    if (std::isfinite(hi)) os << (std::isfinite(lo) ? " and" : "") << " <= " << hi;
    return os.str();
  }
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
};

/// A stage's `type`, checked against its registry (the message lists the registered ones).
template <typename R>
std::string registered_type(const Reader& r, const char* key, const std::string& def, const R& registry) {
  const std::string v = r.text(key, def);
  if (!registry.has(v)) r.fail(key, "one of " + registry.list() + " (registered types)", r.get(key));
  return v;
}

MsmConfig read_msm(const Reader& r, MsmConfig c) {
  r.only({"nodes", "dt", "mass", "stiffness", "damping", "gravity", "table", "max_stretch", "stiffness_factor",
          "damping_factor"});
  c.nodes = r.integer("nodes", c.nodes, 4);
  c.params.dt = r.number("dt", c.params.dt, 0);
  c.params.mass = r.number("mass", c.params.mass, 0, INFINITY, true);
  c.params.stiffness = r.scalar_or_vec3("stiffness", c.params.stiffness);
  c.params.damping = r.number("damping", c.params.damping, 0);
  c.params.gravity = r.vec3("gravity", c.params.gravity);
  if (r.has("table")) {
    const Reader t = r.child("table");
    t.only({"height", "friction"});
    c.params.table = TablePlane{t.number("height", 0.0), t.number("friction", 0.5, 0, 1)};
  }
  c.params.max_stretch = r.number("max_stretch", c.params.max_stretch, 1, INFINITY, true);
  c.stiffness_factor = r.number("stiffness_factor", c.stiffness_factor, 0, INFINITY, true);
  c.damping_factor = r.number("damping_factor", c.damping_factor, 0, INFINITY, true);
  return c;
}

}  // namespace

CellConfig parse_config(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("config '" + source + "': not valid YAML: " + e.what());
  }
  const Reader r(root, "", source);
  r.only({"scenario", "seed", "object", "plant", "model", "tools", "features", "fixed", "perturbations", "target",
          "controller", "sensor", "perception", "robots", "safety", "run"});
  CellConfig c = CellConfig::thesis_default();
  bool sensor_seed_given = false;
  c.scenario = r.text("scenario", c.scenario);
  c.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<int>(c.seed), 0));
  {
    const Reader o = r.child("object");
    o.only({"shape", "size", "radius", "length", "file"});
    c.object.shape = o.choice("shape", c.object.shape, {"block", "disc", "chain", "hemisphere", "file"});
    c.object.size = o.vec3("size", c.object.size);
    if ((c.object.size.array() <= 0).any()) o.fail("size", "[x, y, z] > 0", o.get("size"));
    c.object.radius = o.number("radius", c.object.radius, 0, INFINITY, true);
    c.object.length = o.number("length", c.object.length, 0, INFINITY, true);
    c.object.file = o.text("file", c.object.file);
    if (c.object.shape == "file" && c.object.file.empty()) o.fail("file", "a TetGen stem (shape: file)", o.get("file"));
  }
  c.plant = read_msm(r.child("plant"), c.plant);
  c.model = read_msm(r.child("model"), c.model);
  {
    const Reader t = r.child("tools");
    t.only({"points", "max_speed", "grasp_radius"});
    c.tools = t.points("points", c.tools);
    c.grasp_radius = t.number("grasp_radius", c.grasp_radius, 0);
    c.safety.max_speed = t.number("max_speed", c.safety.max_speed, 0, SafetyOptions::kHardSpeedCap, true);
  }
  {
    const Reader f = r.child("features");
    f.only({"type", "points"});
    c.feature = registered_type(f, "type", c.feature, feature_registry());
    c.features = f.points("points", c.features);
  }
  if (r.has("fixed")) {
    const Reader f = r.child("fixed");
    f.only({"box"});
    c.fixed_box = f.points("box", Eigen::Matrix3Xd(), 2);
    if ((c.fixed_box.col(1).array() < c.fixed_box.col(0).array()).any())
      f.fail("box", "[[min x, y, z], [max x, y, z]] with min <= max", f.get("box"));
  }
  if (r.has("perturbations")) {
    const YAML::Node list = r.get("perturbations");
    if (!list.IsSequence()) r.fail("perturbations", "a list of {point, amplitude, period, until}", list);
    c.perturbations.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      const Reader p(list[i], "perturbations[" + std::to_string(i) + "]", source);
      p.only({"point", "amplitude", "period", "until"});
      Perturbation q;
      if (!p.has("point")) p.fail("point", "[x, y, z]", p.get("point"));
      q.point = p.vec3("point", q.point);
      q.amplitude = p.vec3("amplitude", q.amplitude);
      q.period = p.number("period", q.period, 0, INFINITY, true);
      q.until = p.number("until", q.until, 0);
      c.perturbations.push_back(q);
    }
  }
  const int Q = static_cast<int>(c.features.cols()), M = static_cast<int>(c.tools.cols());
  {
    const Reader t = r.child("target");
    t.only({"mode", "offsets", "positions", "motions", "settle"});
    c.target.mode = t.choice("mode", c.target.mode, {"offset", "positions", "teach"});
    if (c.target.mode == "offset") {
      if (c.target.values.cols() != Q && !t.has("offsets")) t.fail("offsets", std::to_string(Q) + " offsets", t.get("offsets"));
      c.target.values = t.points("offsets", c.target.values, Q);
    } else if (c.target.mode == "positions") {
      if (!t.has("positions")) t.fail("positions", std::to_string(Q) + " positions", t.get("positions"));
      c.target.values = t.points("positions", c.target.values, Q);
    } else {
      const YAML::Node list = t.get("motions");
      if (!list.IsSequence() || list.size() == 0) t.fail("motions", "a non-empty list of {duration, velocities}", list);
      c.target.motions.clear();
      for (size_t i = 0; i < list.size(); ++i) {
        const Reader m(list[i], t.join("motions[" + std::to_string(i) + "]"), source);
        m.only({"duration", "velocities"});
        ToolMotion tm;
        tm.duration = m.number("duration", 1.0, 0, INFINITY, true);
        if (!m.has("velocities")) m.fail("velocities", std::to_string(M) + " tool velocities [vx, vy, vz]", m.get("velocities"));
        tm.velocities = m.points("velocities", Eigen::Matrix3Xd(), M);
        c.target.motions.push_back(tm);
      }
      c.target.settle = t.number("settle", c.target.settle, 0);
    }
  }
  {
    const Reader k = r.child("controller");
    k.only({"type", "gain", "rho", "dt", "feedforward", "pinv_damping", "prediction_periods", "locality", "threads",
            "alpha", "window", "horizon", "min_motion", "excitation", "forgetting", "confidence", "explore_speed",
            "explore_periods", "explore_settle", "kp", "ki", "kd"});
    c.controller = registered_type(k, "type", c.controller, controller_registry());
    c.estimator.alpha = k.number("alpha", c.estimator.alpha, 0, 1, true);
    c.estimator.window = k.integer("window", c.estimator.window, 1, 100000);
    c.estimator.horizon = k.integer("horizon", c.estimator.horizon, 0, 100000);
    c.estimator.min_motion = k.number("min_motion", c.estimator.min_motion, 0);
    c.estimator.excitation = k.number("excitation", c.estimator.excitation, 0, 1, true);
    c.estimator.forgetting = k.number("forgetting", c.estimator.forgetting, 0, 1, true);
    c.estimator.confidence = k.number("confidence", c.estimator.confidence, 0);
    c.estimator.explore_speed = k.number("explore_speed", c.estimator.explore_speed, 0, INFINITY, true);
    c.estimator.explore_periods = k.integer("explore_periods", c.estimator.explore_periods, 1, 100000);
    c.estimator.explore_settle = k.integer("explore_settle", c.estimator.explore_settle, 1, 100000);
    c.pid.kp = k.number("kp", c.pid.kp, 0);
    c.pid.ki = k.number("ki", c.pid.ki, 0);
    c.pid.kd = k.number("kd", c.pid.kd, 0);
    c.pa.gain = k.number("gain", c.pa.gain, 0, INFINITY, true);
    c.clock.rho = k.integer("rho", c.clock.rho, 1, 1000);
    c.clock.dt = k.number("dt", c.clock.dt, 0, INFINITY, true);
    c.pa.feedforward = k.boolean("feedforward", c.controller != "pa_no_b");
    if (c.controller == "pa_no_b") c.pa.feedforward = false;
    c.pa.finite_difference = c.controller == "pa_fd";
    c.pa.pinv_damping = k.number("pinv_damping", c.pa.pinv_damping, 0);
    c.pa.prediction_periods = k.integer("prediction_periods", c.pa.prediction_periods, 1, 1000);
    c.pa.locality = k.boolean("locality", c.pa.locality);
    c.pa.threads = k.integer("threads", c.pa.threads, 1, 64);
  }
  {
    const Reader s = r.child("sensor");
    s.only({"type", "noise", "amplitude", "dropout", "latency", "seed"});
    c.sensor_type = registered_type(s, "type", c.sensor_type, sensor_registry());
    sensor_seed_given = s.has("seed");
    if (sensor_seed_given) c.sensor.seed = static_cast<std::uint64_t>(s.integer("seed", 0, 0));
    const std::string noise = s.choice("noise", c.sensor.noise == NoiseType::kNone      ? "none"
                                                : c.sensor.noise == NoiseType::kUniform ? "uniform"
                                                                                        : "gaussian",
                                       {"none", "uniform", "gaussian"});
    c.sensor.noise = noise == "none" ? NoiseType::kNone : noise == "uniform" ? NoiseType::kUniform : NoiseType::kGaussian;
    c.sensor.amplitude = s.number("amplitude", c.sensor.amplitude, 0);
    c.sensor.dropout = s.number("dropout", c.sensor.dropout, 0, 0.999);
    c.sensor.latency = s.integer("latency", c.sensor.latency, 0, 1000);
  }
  {
    const Reader u = r.child("run");
    u.only({"duration", "converge_threshold", "converge_hold", "diverge_error", "log_nodes_every", "stability_check",
            "progress_every"});
    c.run.duration = u.number("duration", c.run.duration, 0, INFINITY, true);
    c.run.converge_threshold = u.number("converge_threshold", c.run.converge_threshold, 0, INFINITY, true);
    c.run.converge_hold = u.number("converge_hold", c.run.converge_hold, 0);
    c.run.diverge_error = u.number("diverge_error", c.run.diverge_error, 0, INFINITY, true);
    c.run.log_nodes_every = u.integer("log_nodes_every", c.run.log_nodes_every, 0);
    c.run.stability_check = u.boolean("stability_check", c.run.stability_check);
    c.run.progress_every = u.number("progress_every", c.run.progress_every, 0);
  }
  if (!sensor_seed_given) c.sensor.seed = c.seed;
  {
    const Reader p = r.child("perception");
    p.only({"type"});
    c.perception = registered_type(p, "type", c.perception, perception_registry());
  }
  {
    const Reader b = r.child("robots");
    b.only({"type"});
    c.robot = registered_type(b, "type", c.robot, robot_registry());
  }
  {
    const Reader f = r.child("safety");
    f.only({"keep_direction", "max_acceleration", "watchdog_periods", "stretch_soft", "stretch_hard", "force_soft",
            "force_hard", "max_overruns", "max_faults"});
    SafetyOptions& o = c.safety;
    o.keep_direction = f.boolean("keep_direction", o.keep_direction);
    o.max_acceleration = f.number("max_acceleration", o.max_acceleration, 0);
    o.watchdog_periods = f.integer("watchdog_periods", o.watchdog_periods, 1, 100000);
    o.stretch_soft = f.number("stretch_soft", o.stretch_soft, 0);
    o.stretch_hard = f.number("stretch_hard", o.stretch_hard, 0);
    o.force_soft = f.number("force_soft", o.force_soft, 0);
    o.force_hard = f.number("force_hard", o.force_hard, 0);
    o.max_overruns = f.integer("max_overruns", o.max_overruns, 0, 100000);
    o.max_faults = f.integer("max_faults", o.max_faults, 1, 100000);
    try {
      SafetyFilter(o, ControlClock(c.clock.dt, c.clock.rho), 1);  // the filter's own checks (pairs of limits)
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config '" + source + "': " + e.what());
    }
  }
  return c;
}

CellConfig load_config(const std::string& path) {
  std::ifstream in(path);
  MSM_CHECK_ARG(in.good(), "config: cannot open '", path, "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

namespace {
void emit_points(YAML::Emitter& e, const char* key, const Eigen::Matrix3Xd& m) {
  e << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < m.cols(); ++i)
    e << YAML::Flow << std::vector<double>{m(0, i), m(1, i), m(2, i)};
  e << YAML::EndSeq;
}
void emit_vec3(YAML::Emitter& e, const char* key, const Eigen::Vector3d& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << std::vector<double>{v[0], v[1], v[2]};
}
void emit_msm(YAML::Emitter& e, const char* key, const MsmConfig& m) {
  e << YAML::Key << key << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "nodes" << YAML::Value << m.nodes;
  if (std::string(key) == "plant") e << YAML::Key << "dt" << YAML::Value << m.params.dt;
  e << YAML::Key << "mass" << YAML::Value << m.params.mass;
  emit_vec3(e, "stiffness", m.params.stiffness);
  e << YAML::Key << "damping" << YAML::Value << m.params.damping;
  emit_vec3(e, "gravity", m.params.gravity);
  if (m.params.table) {
    e << YAML::Key << "table" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "height" << YAML::Value
      << m.params.table->height << YAML::Key << "friction" << YAML::Value << m.params.table->friction << YAML::EndMap;
  }
  e << YAML::Key << "max_stretch" << YAML::Value << m.params.max_stretch;
  e << YAML::Key << "stiffness_factor" << YAML::Value << m.stiffness_factor;
  e << YAML::Key << "damping_factor" << YAML::Value << m.damping_factor;
  e << YAML::EndMap;
}
}  // namespace

std::string to_yaml(const CellConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  e << YAML::Key << "scenario" << YAML::Value << c.scenario;
  e << YAML::Key << "seed" << YAML::Value << c.seed;
  e << YAML::Key << "object" << YAML::Value << YAML::BeginMap << YAML::Key << "shape" << YAML::Value << c.object.shape;
  emit_vec3(e, "size", c.object.size);
  e << YAML::Key << "radius" << YAML::Value << c.object.radius << YAML::Key << "length" << YAML::Value << c.object.length;
  if (!c.object.file.empty()) e << YAML::Key << "file" << YAML::Value << c.object.file;
  e << YAML::EndMap;
  emit_msm(e, "plant", c.plant);
  emit_msm(e, "model", c.model);
  e << YAML::Key << "tools" << YAML::Value << YAML::BeginMap;
  emit_points(e, "points", c.tools);
  e << YAML::Key << "max_speed" << YAML::Value << c.safety.max_speed;
  e << YAML::Key << "grasp_radius" << YAML::Value << c.grasp_radius << YAML::EndMap;
  e << YAML::Key << "features" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "type" << YAML::Value << c.feature;
  emit_points(e, "points", c.features);
  e << YAML::EndMap;
  if (c.fixed_box.cols() == 2) {
    e << YAML::Key << "fixed" << YAML::Value << YAML::BeginMap;
    emit_points(e, "box", c.fixed_box);
    e << YAML::EndMap;
  }
  if (!c.perturbations.empty()) {
    e << YAML::Key << "perturbations" << YAML::Value << YAML::BeginSeq;
    for (const Perturbation& p : c.perturbations) {
      e << YAML::BeginMap;
      emit_vec3(e, "point", p.point);
      emit_vec3(e, "amplitude", p.amplitude);
      e << YAML::Key << "period" << YAML::Value << p.period << YAML::Key << "until" << YAML::Value << p.until;
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  e << YAML::Key << "target" << YAML::Value << YAML::BeginMap << YAML::Key << "mode" << YAML::Value << c.target.mode;
  if (c.target.mode == "offset") emit_points(e, "offsets", c.target.values);
  if (c.target.mode == "positions") emit_points(e, "positions", c.target.values);
  if (c.target.mode == "teach") {
    e << YAML::Key << "motions" << YAML::Value << YAML::BeginSeq;
    for (const ToolMotion& m : c.target.motions) {
      e << YAML::BeginMap << YAML::Key << "duration" << YAML::Value << m.duration;
      emit_points(e, "velocities", m.velocities);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq << YAML::Key << "settle" << YAML::Value << c.target.settle;
  }
  e << YAML::EndMap;
  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "type" << YAML::Value << c.controller << YAML::Key << "gain" << YAML::Value << c.pa.gain;
  e << YAML::Key << "rho" << YAML::Value << c.clock.rho << YAML::Key << "dt" << YAML::Value << c.clock.dt;
  e << YAML::Key << "feedforward" << YAML::Value << c.pa.feedforward << YAML::Key << "pinv_damping" << YAML::Value
    << c.pa.pinv_damping << YAML::Key << "prediction_periods" << YAML::Value << c.pa.prediction_periods;
  e << YAML::Key << "locality" << YAML::Value << c.pa.locality << YAML::Key << "threads" << YAML::Value
    << c.pa.threads;
  e << YAML::Key << "alpha" << YAML::Value << c.estimator.alpha << YAML::Key << "window" << YAML::Value
    << c.estimator.window << YAML::Key << "horizon" << YAML::Value << c.estimator.horizon
    << YAML::Key << "min_motion" << YAML::Value << c.estimator.min_motion
    << YAML::Key << "excitation" << YAML::Value << c.estimator.excitation << YAML::Key << "forgetting"
    << YAML::Value << c.estimator.forgetting;
  e << YAML::Key << "confidence" << YAML::Value << c.estimator.confidence << YAML::Key << "explore_speed"
    << YAML::Value << c.estimator.explore_speed << YAML::Key << "explore_periods" << YAML::Value
    << c.estimator.explore_periods << YAML::Key << "explore_settle" << YAML::Value << c.estimator.explore_settle;
  e << YAML::Key << "kp" << YAML::Value << c.pid.kp << YAML::Key << "ki" << YAML::Value << c.pid.ki << YAML::Key
    << "kd" << YAML::Value << c.pid.kd << YAML::EndMap;
  const char* noise = noise_name(c.sensor.noise);
  e << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap << YAML::Key << "type" << YAML::Value << c.sensor_type;
  e << YAML::Key << "noise" << YAML::Value << noise;
  e << YAML::Key << "amplitude" << YAML::Value << c.sensor.amplitude << YAML::Key << "dropout" << YAML::Value
    << c.sensor.dropout << YAML::Key << "latency" << YAML::Value << c.sensor.latency << YAML::Key << "seed"
    << YAML::Value << c.sensor.seed << YAML::EndMap;
  e << YAML::Key << "perception" << YAML::Value << YAML::BeginMap << YAML::Key << "type" << YAML::Value << c.perception
    << YAML::EndMap;
  e << YAML::Key << "robots" << YAML::Value << YAML::BeginMap << YAML::Key << "type" << YAML::Value << c.robot
    << YAML::EndMap;
  {
    const SafetyOptions& o = c.safety;
    e << YAML::Key << "safety" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "keep_direction" << YAML::Value << o.keep_direction;
    e << YAML::Key << "max_acceleration" << YAML::Value << o.max_acceleration;
    e << YAML::Key << "watchdog_periods" << YAML::Value << o.watchdog_periods;
    e << YAML::Key << "stretch_soft" << YAML::Value << o.stretch_soft << YAML::Key << "stretch_hard" << YAML::Value
      << o.stretch_hard;
    e << YAML::Key << "force_soft" << YAML::Value << o.force_soft << YAML::Key << "force_hard" << YAML::Value
      << o.force_hard;
    e << YAML::Key << "max_overruns" << YAML::Value << o.max_overruns << YAML::Key << "max_faults" << YAML::Value
      << o.max_faults;
    e << YAML::EndMap;
  }
  e << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "duration" << YAML::Value << c.run.duration;
  e << YAML::Key << "converge_threshold" << YAML::Value << c.run.converge_threshold;
  e << YAML::Key << "converge_hold" << YAML::Value << c.run.converge_hold;
  e << YAML::Key << "diverge_error" << YAML::Value << c.run.diverge_error;
  e << YAML::Key << "log_nodes_every" << YAML::Value << c.run.log_nodes_every;
  e << YAML::Key << "stability_check" << YAML::Value << c.run.stability_check;
  e << YAML::Key << "progress_every" << YAML::Value << c.run.progress_every;
  e << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace msm
