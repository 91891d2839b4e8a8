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
    if (!r.has("arms")) return;
    const YAML::Node list = r.get("arms");
    if (!list.IsSequence() || list.size() == 0) r.fail("arms", "a non-empty list of {model, position, ...}", list);
    c.arms.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      const Reader a(list[i], r.join("arms[" + std::to_string(i) + "]"), r.source());
      a.only({"model", "position", "rotation", "base_file", "stick", "tilt", "joints"});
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
      c.arms.push_back(arm);
    }
  };
  arms.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const ArmConfig& a : c.arms) {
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
  arms.present = [](const CellConfig& c) { return !c.arms.empty(); };
  s.push_back({"robots",
               "what moves the tools",
               {registered(
                    "type", [](CellConfig& c) -> std::string& { return c.robot; }, &robot_registry,
                    "the robots (registry): kinematic | viper (ViSP's Viper 850 / 650 arms, simulated, msm::visp) | "
                    "viper_hw (the real arms, where ViSP has their drivers)"),
                arms,
                number(
                    "max_joint_speed", [](CellConfig& c) -> double& { return c.max_joint_speed; }, 0, INFINITY, true,
                    "rad/s", "type viper: every joint's speed limit (a faster command is scaled, its direction kept)")},
               [](const Reader& r, CellConfig& c) {
                 if (!c.arms.empty() && c.arms.size() != static_cast<size_t>(c.tools.cols()))
                   r.fail("arms", "one arm per tool (" + std::to_string(c.tools.cols()) + ")", r.get("arms"));
               }});
}

void add_safety(std::vector<Section>& s) {
  const auto o = [](CellConfig& c) -> SafetyOptions& { return c.safety; };
  Section t{"safety", "the filter between the controller and the robots", {}, {}};
  t.keys.push_back(boolean(
      "keep_direction", [o](CellConfig& c) -> bool& { return o(c).keep_direction; },
      "saturate with one factor for all tools (the command's direction kept); false: each "
      "tool clipped on its own"));
  t.keys.push_back(number(
      "max_acceleration", [o](CellConfig& c) -> double& { return o(c).max_acceleration; }, 0, INFINITY, false, "m/s^2",
      "limit on the change of a tool's velocity (0: off)"));
  t.keys.push_back(integer(
      "watchdog_periods", [o](CellConfig& c) -> int& { return o(c).watchdog_periods; }, 1, 100000,
      "no fresh measurement (by stamp) for this many periods: halt"));
  t.keys.push_back(number(
      "stretch_soft", [o](CellConfig& c) -> double& { return o(c).stretch_soft; }, 0, INFINITY, false, "",
      "twin spring stretch L/l0 above which the tools slow down (0: off)"));
  t.keys.push_back(number(
      "stretch_hard", [o](CellConfig& c) -> double& { return o(c).stretch_hard; }, 0, INFINITY, false, "",
      "... at which they stop and the run ends (0: off)"));
  t.keys.push_back(number(
      "force_soft", [o](CellConfig& c) -> double& { return o(c).force_soft; }, 0, INFINITY, false, "N",
      "reaction force at a tool above which the tools slow down (0: off)"));
  t.keys.push_back(number(
      "force_hard", [o](CellConfig& c) -> double& { return o(c).force_hard; }, 0, INFINITY, false, "N",
      "... at which they stop and the run ends (0: off)"));
  t.keys.push_back(integer(
      "max_overruns", [o](CellConfig& c) -> int& { return o(c).max_overruns; }, 0, 100000,
      "late periods in a row that end the run (0: count only)"));
  t.keys.push_back(integer(
      "max_faults", [o](CellConfig& c) -> int& { return o(c).max_faults; }, 1, 100000,
      "non-finite commands or measurements in a row that end the run"));
  t.keys.push_back(number(
      "min_feature_condition", [o](CellConfig& c) -> double& { return o(c).min_feature_condition; }, 0, 1, false, "",
      "the measured feature's condition (logged as feature_condition) below "
      "which the tools are held still, its interaction matrix not trusted (0: off)"));
  t.keys.push_back(number(
      "error_growth", [o](CellConfig& c) -> double& { return o(c).error_growth; }, 0, INFINITY, false, "",
      "model watchdog: the measured error above this x its first value (and above "
      "error_growth_min) holds the tools and ends the run (0: off)"));
  t.keys.push_back(number(
      "error_growth_min", [o](CellConfig& c) -> double& { return o(c).error_growth_min; }, 0, INFINITY, false, "m",
      "... and above this"));
  t.keys.push_back(integer(
      "opposite_periods", [o](CellConfig& c) -> int& { return o(c).opposite_periods; }, 0, 100000,
      "model watchdog: the features' measured displacement over this many periods "
      "against the twin's predicted one (both above opposite_min_motion) ends the run (0: off; off by default: "
      "the twin's motion after a projection on the markers is no prediction)"));
  t.keys.push_back(number(
      "opposite_min_motion", [o](CellConfig& c) -> double& { return o(c).opposite_min_motion; }, 0, INFINITY, false,
      "m", "... both displacements longer than this"));
  const auto arm_key = [&](const char* name, double SafetyOptions::*field, const char* unit, const char* doc) {
    t.keys.push_back(number(
        name, [o, field](CellConfig& c) -> double& { return o(c).*field; }, 0, INFINITY, false, unit, doc));
  };
  arm_key("joint_margin_soft", &SafetyOptions::joint_margin_soft, "rad",
          "arms: a joint this near its limit slows the tools (0: off)");
  arm_key("joint_margin_hard", &SafetyOptions::joint_margin_hard, "rad", "... this near stops them and ends the run");
  arm_key("condition_soft", &SafetyOptions::condition_soft, "",
          "arms: the condition number of an arm's Jacobian above which the tools slow (MoveIt Servo's 17; 0: off)");
  arm_key("condition_hard", &SafetyOptions::condition_hard, "", "... at which they stop (MoveIt Servo's 30)");
  arm_key("clearance_soft", &SafetyOptions::clearance_soft, "m",
          "arms: the distance between two arms' link capsules below which the tools slow (0: off)");
  arm_key("clearance_hard", &SafetyOptions::clearance_hard, "m", "... at which they stop");
  arm_key("link_radius", &SafetyOptions::link_radius, "m", "arms: the radius of their link capsules");
  {
    Key box{"workspace",
            "[[min x, y, z], [max x, y, z]]",
            "m",
            "min < max",
            "a box every tool point must stay in (control frame): the tools slow within workspace_margin of its "
            "faces and stop outside it (any robots)",
            {},
            {},
            {}};
    box.read = [o](const Reader& r, CellConfig& c) {
      if (!r.has("workspace")) return;
      const Eigen::Matrix3Xd b = r.points("workspace", Eigen::Matrix3Xd(), 2);
      if ((b.col(1).array() <= b.col(0).array()).any())
        r.fail("workspace", "[[min x, y, z], [max x, y, z]] with min < max", r.get("workspace"));
      o(c).workspace = b;
    };
    box.emit = [](YAML::Emitter& e, const CellConfig& c) { emit_points(e, c.safety.workspace); };
    box.present = [](const CellConfig& c) { return c.safety.workspace.cols() == 2; };
    t.keys.push_back(box);
  }
  arm_key("workspace_margin", &SafetyOptions::workspace_margin, "m", "the slow-down band inside safety.workspace");
  t.check = [](const Reader&, CellConfig& c) {
    SafetyFilter(c.safety, ControlClock(c.clock.dt, c.clock.rho), 1);  // the pairs of limits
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
