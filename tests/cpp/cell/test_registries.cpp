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
  controller_registry().add("hold", [](const CellConfig&, const StageContext& ctx) -> std::shared_ptr<Controller> {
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

}  // namespace
}  // namespace msm
