// The schema's robots and safety sections.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

namespace {

void add_robots(std::vector<Section>& s) {
  Key arms{"arms",
           "list of {model, position, rotation, base_file, stick, tilt, joints}",
           "-, m, rad, -, m, deg, rad",
           "",
           "type viper: one arm per tool, its base cMf in the control frame (position and theta-u, or "
           "base_file: a 4 x 4 matrix), the stick from flange to tip, its lean from the vertical toward the base "
           "(default 45), the first joints (6; default: solved to put the tip on the tool's point)",
           {},
           {},
           {}};
  arms.read = [](const Reader& r, CellConfig& c) {
    if (!r.given("arms", "a non-empty list of {model, position, ...}")) return;
    c.robots.arms.clear();
    r.mappings("arms", {"model", "position", "rotation", "base_file", "stick", "tilt", "joints"},
               [&](const Reader& a, size_t) {
                 ArmConfig arm;
                 arm.model = a.choice("model", arm.model, {"viper850", "viper650"});
                 arm.position = a.vec3("position", arm.position);
                 arm.rotation = a.vec3("rotation", arm.rotation);
                 arm.base_file = resolve_path(a, "base_file", a.text("base_file", ""), PathKind::kFile);
                 arm.stick = a.number("stick", arm.stick, 0, INFINITY, true);
                 arm.tilt = a.number("tilt", arm.tilt, 0, 80);
                 if (a.has("joints")) {
                   const YAML::Node q = a.get("joints");
                   if (!q.IsSequence() || q.size() != 6) a.fail("joints", "a list of 6 joint values (rad)", q);
                   arm.joints.resize(6);
                   for (int j = 0; j < 6; ++j) {
                     try {
                       arm.joints[j] = q[j].as<double>();
                     } catch (const YAML::Exception&) {
                       a.fail("joints", "a list of 6 joint values (rad)", q);
                     }
                     if (!std::isfinite(arm.joints[j])) a.fail("joints", "finite joint values (rad)", q);
                   }
                 }
                 c.robots.arms.push_back(arm);
               });
  };
  arms.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const ArmConfig& a : c.robots.arms) {
      e << YAML::BeginMap << YAML::Key << "model" << YAML::Value << a.model << YAML::Key << "position" << YAML::Value;
      emit_vec3(e, a.position);
      e << YAML::Key << "rotation" << YAML::Value;
      emit_vec3(e, a.rotation);
      if (!a.base_file.empty()) e << YAML::Key << "base_file" << YAML::Value << a.base_file;
      e << YAML::Key << "stick" << YAML::Value << a.stick << YAML::Key << "tilt" << YAML::Value << a.tilt;
      if (a.joints.size()) {
        e << YAML::Key << "joints" << YAML::Value << YAML::Flow
          << std::vector<double>(a.joints.data(), a.joints.data() + a.joints.size());
      }
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  arms.present = [](const CellConfig& c) { return !c.robots.arms.empty(); };
  s.push_back(
      {"robots",
       "what moves the tools",
       {registered(
            "type", [](CellConfig& c) -> std::string& { return c.robots.type; }, &robot_registry,
            "the robots (registry): kinematic | viper (ViSP's Viper 850 / 650 arms, simulated, msm::visp) | "
            "viper_hw (the real arms, where ViSP has their drivers)"),
        arms,
        number(
            "max_joint_speed", [](CellConfig& c) -> double& { return c.robots.max_joint_speed; }, 0, INFINITY, true,
            "rad/s", "type viper: every joint's speed limit (a faster command is scaled, its direction kept)")},
       [](const Reader& r, CellConfig& c) {
         if (!c.robots.arms.empty() && c.robots.arms.size() != static_cast<size_t>(c.tools.points.cols()))
           r.fail("arms", "one arm per tool (" + std::to_string(c.tools.points.cols()) + ")", r.get("arms"));
       }});
}

void add_safety(std::vector<Section>& s) {
  const Ref<SafetyOptions> o = [](CellConfig& c) -> SafetyOptions& { return c.safety; };
  Section t{"safety", "the filter between the controller and the robots", {}, {}};
  add_keys(t.keys, o);
  Key& box = key_named(t.keys, "workspace");
  box.read = [o](const Reader& r, CellConfig& c) {
    if (r.written_null("workspace")) o(c).workspace.resize(3, 0);  // null: no workspace
    if (!r.has("workspace")) return;
    const Eigen::Matrix3Xd b = r.points("workspace", Eigen::Matrix3Xd(), 2);
    if ((b.col(1).array() <= b.col(0).array()).any())
      r.fail("workspace", "[[min x, y, z], [max x, y, z]] with min < max", r.get("workspace"));
    o(c).workspace = b;
  };
  box.emit = [](YAML::Emitter& e, const CellConfig& c) { emit_points(e, c.safety.workspace); };
  box.present = [](const CellConfig& c) { return c.safety.workspace.cols() == 2; };
  t.check = [](const Reader&, CellConfig& c) {
    SafetyFilter(c.safety, ControlClock(c.controller.clock.dt, c.controller.clock.rho), 1);  // the pairs of limits
  };
  s.push_back(t);
}

}  // namespace

void add_robot_sections(std::vector<Section>& s) {
  add_robots(s);
  add_safety(s);
}

}  // namespace detail
}  // namespace msm
