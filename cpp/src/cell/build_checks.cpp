// What build_cell refuses before it builds anything (build_steps.hpp): bad input named by
// its keys, in the first second.
#include <tuple>

#include "build_steps.hpp"
#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"

namespace msm {
namespace detail {

namespace {

/// What each part of perception.type reads from the simulated sensors (sensor.type markers,
/// depth, rgbd): a pairing that cannot work is bad input here, not a fault at the first
/// period. Other sensors (a recording, a Python one, a camera) say what they give only when run.
void check_sensing(const CellConfig& c) {
  const std::string& sensor = c.sensor.type;
  const bool points = sensor == "markers", depth = sensor == "depth" || sensor == "rgbd", colour = sensor == "rgbd";
  if (!points && !depth) return;
  const bool texture = c.perception.cloud.texture_points > 0;
  for (const std::string& part : feature_parts(c.perception.type)) {
    std::string needs;
    if (part == "markers" && !points)
      needs = "sensor.type markers";
    else if (part == "image_markers" && !colour)
      needs = "sensor.type rgbd";
    else if (part == "cloud" && texture && !colour)
      needs = "sensor.type rgbd (its colour images, for perception.texture_points)";
    else if (part == "cloud" && !depth)
      needs = "sensor.type depth or rgbd";
    MSM_CHECK_ARG(needs.empty(), "perception.type ", c.perception.type, ": its part '", part, "' reads what ", needs,
                  " gives; sensor.type is ", sensor);
  }
}

}  // namespace

/// What can be refused before any mesh is built: the robot's inputs (its registered
/// precheck: the arms' reach), meshes too large to build (run.max_nodes) and an
/// identification that cannot identify, a perception that reads what the sensor does not
/// give, tools outside the workspace, a friction a mass-spring object cannot have.
void check_before_building(const CellConfig& c) {
  check_sensing(c);
  const auto& box = c.safety.workspace;
  if (box.cols() == 2)
    for (Eigen::Index l = 0; l < c.tools.points.cols(); ++l)
      MSM_CHECK_ARG(((c.tools.points.col(l) - box.col(0)).array() >= 0).all() &&
                        ((box.col(1) - c.tools.points.col(l)).array() >= 0).all(),
                    "safety.workspace: tools.points[", l, "] = (", c.tools.points.col(l).transpose(),
                    ") starts outside it: the tools would stop at the first period");
  for (const auto& [key, params, msm, hint] :
       {std::tuple{"plant.table.friction", &c.plant.params, c.plant.physics != "fem", " (plant.physics fem takes any)"},
        std::tuple{"model.table.friction", &c.model.params, true, ""}})
    MSM_CHECK_ARG(!msm || !params->table || params->table->friction <= 1, key, " = ", params->table->friction,
                  ": a mass-spring object's friction coefficient is in [0, 1]", hint);
  StageContext given;  // what the config gives, nothing built
  given.num_tools = static_cast<int>(c.tools.points.cols());
  given.num_points = static_cast<int>(c.features.points.cols());
  given.tool_points = c.tools.points;
  given.config = &c;
  robot_registry().precheck(c.robots.type, c.robots, given);  // e.g. an arm that cannot reach its tool
  const bool meshed = c.object.shape != "file" && c.object.shape != "mesh";
  for (const auto& [key, nodes, used] : {std::tuple{"plant.nodes", c.plant.nodes, meshed},
                                         std::tuple{"model.nodes", c.model.nodes, meshed && c.model.file.empty()}})
    MSM_CHECK_ARG(!used || nodes <= c.run.max_nodes, key, " = ", nodes, " is above run.max_nodes = ", c.run.max_nodes,
                  ": a mesh that large takes many minutes and gigabytes to build (raise run.max_nodes to build it "
                  "anyway)");
  if (!c.identify.enabled) return;
  const IdentifyOptions& f = c.identify.options;
  MSM_CHECK_ARG(f.fit_stiffness || f.fit_damping || f.fit_spring_damping,
                "identify.enabled: nothing to fit "
                "(identify.fit_stiffness, identify.fit_damping and identify.fit_spring_damping are all false)");
  MSM_CHECK_ARG(c.sensor.dropout == 0, "identify.enabled: sensor.dropout = ", c.sensor.dropout,
                " loses measurements; the excitation needs every period's (sensor.dropout 0, or identify online: "
                "identify.online)");
  MSM_CHECK_ARG(c.identify.speed <= c.safety.max_speed, "identify.speed = ", c.identify.speed,
                " m/s exceeds tools.max_speed = ", c.safety.max_speed, " m/s");
  // Tool l's axis a moves as a sine of (dim l + a + 1) cycles over the excitation: the
  // highest, dim M, needs more than two periods a cycle to be seen at all.
  const int dim = c.object.shape == "chain" ? 1 : c.object.shape == "disc" ? 2 : 3;  // the meshes' dimension
  const int sines = dim * static_cast<int>(c.tools.points.cols()), needed = 2 * sines + 1;
  MSM_CHECK_ARG(c.identify.periods >= needed, "identify.periods = ", c.identify.periods, " is too short for ",
                c.tools.points.cols(), " tools: each tool axis moves as its own sine, up to ", sines,
                " cycles over the excitation, which needs at least ", needed, " periods to be measured");
}

}  // namespace detail
}  // namespace msm
