// The stage registries.
#define MSM_TEST_CELL
#include "common/fakes.hpp"
#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/registries.hpp"
#include "msm/model/stiffness.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

TEST(Registry, AnUnknownTypeListsTheRegisteredOnes) {
  CellConfig c = test::small_cell_config();
  c.features.type = "contour";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                           {"features.type", "unknown type 'contour'", "points"});
  c = test::small_cell_config();
  c.robots.type = "viper850";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"robots.type", "kinematic"});
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {type: icp}\n"); },
                                           {"perception.type", "markers", "icp"});
  // A new controller is one registration away; the cell builds it by name.
  controller_registry().add(
      "hold", [](const ControllerConfig&, const StageContext& ctx) -> std::shared_ptr<Controller> {
        struct Hold : Controller {
          int M, d;
          Hold(int m, int dd) : M(m), d(dd) {}
          std::string name() const override { return "hold"; }
          int num_tools() const override { return M; }
          int dimension() const override { return d; }
          Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                  const ModelTwin&, double) override {
            return Eigen::Matrix3Xd::Zero(3, M);
          }
        };
        return std::make_shared<Hold>(ctx.num_tools, ctx.feature->dimension());
      });
  c = parse_config("controller: {type: hold}\n");  // a registered type is a config value at once
  EXPECT_EQ(c.controller.type, "hold");
  c = test::small_cell_config();
  c.controller.type = "hold";
  c.run.duration = 0.3;
  const RunSummary s = test::run_cell(c);
  EXPECT_EQ(s.controller, "hold");
  EXPECT_EQ(s.max_tool_speed_mps, 0.0);
}

// A factory reads its own section; what a section borrows from another the cell copies in.
TEST(Registry, EachFactoryGetsItsSectionAsTheCellResolvedIt) {
  CellConfig c = test::small_cell_config();
  c.safety.max_speed = 0.02;
  c.safety.max_acceleration = 0.5;
  c.safety.workspace.resize(3, 2);
  c.safety.workspace << -0.1, 0.3, -0.1, 0.3, 0.0, 0.2;
  c.safety.workspace_margin = 0.01;
  c.safety.stretch_soft = 1.4;
  c.controller.mpc.max_force = 3.0;  // its own bound stays
  const ControllerConfig k = controller_section(c);
  EXPECT_EQ(k.mpc.max_speed, 0.02);
  EXPECT_EQ(k.mpc.max_acceleration, 0.5);
  EXPECT_NEAR(k.mpc.workspace(0, 0), -0.09, 1e-15);
  EXPECT_NEAR(k.mpc.workspace(2, 1), 0.19, 1e-15);
  EXPECT_EQ(k.mpc.max_stretch, 1.4);
  EXPECT_EQ(k.mpc.max_force, 3.0);
  EXPECT_EQ(k.pa.gain, c.controller.pa.gain);
  c.perception.image_markers.colour = Eigen::Vector3d(10, 200, 30);
  c.perception.image_markers.marker_radius = 0.004;
  const SensorConfig s = sensor_section(c);
  EXPECT_EQ(s.depth.marker_colour, Eigen::Vector3d(10, 200, 30));
  EXPECT_EQ(s.depth.marker_radius, 0.004);

  // The cell hands a factory that section, and the tools' points in the context.
  c = test::small_cell_config();
  c.controller.pa.gain = 0.37;
  static double gain_seen = 0;  // static: the registry outlives the test
  static Eigen::Matrix3Xd tools_seen;
  controller_registry().add("probe", [](const ControllerConfig& k, const StageContext& ctx) {
    gain_seen = k.pa.gain;
    tools_seen = ctx.tool_points;
    return controller_registry().make("pa", k, ctx);
  });
  c.controller.type = "probe";
  build_cell(c);
  EXPECT_EQ(gain_seen, 0.37);
  EXPECT_EQ(tools_seen, c.tools.points);
}

}  // namespace
}  // namespace msm
