#pragma once
// The steps of build_cell (internal to cpp/src/cell): what is refused before anything is built
// (build_checks.cpp), where the config's points fall on the meshes (layout.cpp) and the
// identification run on the cell (identify_on_cell.cpp).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "msm/cell/cell.hpp"

namespace msm {
namespace detail {

/// The object's mesh at `nodes` nodes (errors named `which`.nodes / object).
Mesh make_mesh(const ObjectConfig& o, int nodes, const char* which);
/// The nearest node of each point; a point farther than the mesh's resolution from every
/// node is off the object: an error naming the key, the point and the distance (no check
/// with an empty key).
std::vector<int> map_points(const Mesh& mesh, const Eigen::Matrix3Xd& points, const std::string& key = "",
                            const char* which = "");
void check_distinct(const std::vector<int>& tools, const std::vector<int>& features, const char* mesh);
/// target.mode file: the feature points' desired positions from `path`, either the Q points
/// in order or every node of the plant mesh (then read at the feature nodes).
Eigen::Matrix3Xd desired_shape(const std::string& path, const std::vector<int>& features, int plant_nodes);
/// features.select surface: the config with its feature points chosen among the plant mesh's
/// contour or surface nodes (after features.points for a mixed type), select then points.
CellConfig with_surface_features(const CellConfig& c);
/// The meshes and the nodes of the config's points on each: cell.plant_mesh, model_mesh,
/// plant_tools, plant_features, model_tools, model_features, plant_fixed, model_fixed.
void lay_out(Cell& cell, const CellConfig& c);
/// The MSM's parameters with its stiffness and damping factors applied.
ModelParams scaled(const MsmConfig& m);
/// Refuses a run whose simulated plant would take more than run.max_plant_cost (`cost`, s).
void check_plant_cost(const CellConfig& c, double cost, const Mesh& plant_mesh, const ControlClock& clock);
/// What can be refused before any mesh is built (build_checks.cpp).
void check_before_building(const CellConfig& c);
/// identify.enabled: the excitation through the cell's robot and sensor (as on a real cell),
/// then the fit of the twin's model to the measured markers (cell.phase_wall_s gets both).
IdentificationResult identify_on_cell(Cell& cell, const CellConfig& c);

}  // namespace detail
}  // namespace msm
