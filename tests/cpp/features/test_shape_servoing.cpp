// Chapter 5's scenarios: the PA on shape features, in the thesis's conditions (MSM plant,
// no gravity), run from the example configs.
#include <gtest/gtest.h>

#include <cmath>

#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/loop.hpp"

namespace msm {
namespace {

RunSummary run_example(const std::string& name, CellConfig* edited = nullptr, test::MemoryLog* log = nullptr) {
  CellConfig c = load_config(std::string(MSM_SOURCE_DIR "/examples/") + name);
  if (edited) {
    *edited = c;
    return RunSummary{};
  }
  return test::run_cell(c, log);
}

TEST(ShapeServoing, TheDiscReachesItsTaughtContourByItsFourierDescriptors) {
  // Figs. 5.1-5.3, p_c = 6: dim s = 15 > 12 DOF, yet |s - s*| falls to 1 % and the contour
  // to within 4 % of its first Hausdorff distance (the thesis: under 3 %).
  test::MemoryLog log;
  const RunSummary s = run_example("fig5_2_disc_contour_fourier_p6.yaml", nullptr, &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.feature, "contour_fourier");
  EXPECT_EQ(s.feature_dimension, 15);
  EXPECT_LE(s.final_feature_error, 0.01 * s.initial_feature_error);
  EXPECT_LT(s.final_hausdorff_m, 0.04 * s.initial_hausdorff_m);
  EXPECT_GT(s.initial_hausdorff_m, 5e-3);  // a real deformation: 7.5 mm
  ASSERT_FALSE(log.records.empty());
  EXPECT_EQ(log.records.front().rank, 12);  // under-actuated: rank A_s = 12 < 15
  for (const PeriodRecord& r : log.records) {
    EXPECT_TRUE(std::isfinite(r.feature_error));
    EXPECT_TRUE(std::isfinite(r.hausdorff));
    EXPECT_GT(r.feature_condition, 0.1);  // 32 points, 13 coefficients: a well-posed fit throughout
    EXPECT_GE(r.feature_condition, s.min_feature_condition);
  }
}

TEST(ShapeServoing, AMixedVectorOfAPointAndTheContourReachesItsTarget) {
  // One interior point stacked before the contour's descriptors (dim 17, 12 DOF): both
  // parts reach the taught target; the summary says the rank of A_s (12 < 17).
  test::MemoryLog log;
  const RunSummary s = run_example("disc_points_and_contour_fourier.yaml", nullptr, &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.feature, "points+contour_fourier");
  EXPECT_EQ(s.feature_dimension, 17);
  EXPECT_EQ(s.tool_dof, 12);
  EXPECT_EQ(s.max_rank, 12);
  EXPECT_EQ(s.min_rank, 12);
  // The contour within 12 % of its first Hausdorff distance (recorded: 10 %, 0.77 of 7.55 mm,
  // with the energy-weighted inverse of the defaults; 4.6 % with energy_weight 0).
  EXPECT_LT(s.final_hausdorff_m, 0.12 * s.initial_hausdorff_m);
  ASSERT_FALSE(log.records.empty());
  const PeriodRecord& first = log.records.front();
  const PeriodRecord& last = log.records.back();
  ASSERT_EQ(first.measurement.cols(), 33);  // the point, then the 32 contour points
  const double point_start = (first.measurement.col(0) - first.target.col(0)).norm();
  const double point_end = (last.measurement.col(0) - last.target.col(0)).norm();
  EXPECT_GT(point_start, 1e-3);              // the centre has to move: 2.2 mm
  EXPECT_LT(point_end, 0.05 * point_start);  // and gets there
}

TEST(ShapeServoing, WithTheOnePeriodJacobianTheContourFoldsAndTheRunStopsSaying) {
  // The thesis's one-period A: the contour points between the tools barely move within a
  // period, the commands saturate and the contour folds; the descriptor then cannot be
  // computed and the run stops, every period before it in the log.
  CellConfig c;
  run_example("fig5_2_disc_contour_fourier_p6.yaml", &c);
  c.controller.pa.quasi_static = false;
  c.controller.pa.pinv_damping = 0;
  // By default the model watchdog sees the contour's error double first and stops the run.
  const RunSummary w = test::run_cell(c);
  EXPECT_FALSE(w.converged);
  EXPECT_EQ(w.end_reason.rfind("safety: model watchdog: the error grew", 0), 0u) << w.end_reason;
  c.safety.error_growth = 0;  // without it, the fold itself
  c.safety.opposite_periods = 0;
  test::MemoryLog log;
  const RunSummary s = test::run_cell(c, &log);
  EXPECT_FALSE(s.converged);
  EXPECT_GT(s.periods, w.periods);
  EXPECT_NE(s.end_reason.find("not star-shaped"), std::string::npos) << s.end_reason;
  EXPECT_GT(s.final_hausdorff_m, s.initial_hausdorff_m);  // the contour went away from its target
  EXPECT_EQ(static_cast<int>(log.records.size()), s.periods);
  EXPECT_GT(s.saturated_periods, s.periods / 3);
}

TEST(ShapeServoing, TheHemisphereReachesItsTaughtSurfaceByItsMoments) {
  // Figs. 5.10-5.12 with M = 3 (9 DOF < 11): |s - s*| under 5 %, the surface within 5 % of
  // its first Hausdorff distance; and Figs. 5.13-5.15, M = 2 with the base held, within 8 %
  // (recorded: 7.0 %, 0.34 of 4.85 mm, with the energy-weighted inverse of the defaults;
  // 3.3 % with energy_weight 0).
  for (const char* name : {"fig5_11_hemisphere_moments_3_tools.yaml", "fig5_14_hemisphere_moments_2_tools.yaml"}) {
    const RunSummary s = run_example(name);
    EXPECT_TRUE(s.converged) << name << ": " << s.end_reason;
    EXPECT_EQ(s.feature, "moments");
    EXPECT_LE(s.final_feature_error, 0.05 * s.initial_feature_error) << name;
    const double surface = std::string(name).find("2_tools") != std::string::npos ? 0.08 : 0.05;
    EXPECT_LT(s.final_hausdorff_m, surface * s.initial_hausdorff_m) << name;
  }
}

TEST(ShapeServoing, TwoToolsShapeTheHemisphereBySphericalFourierDescriptorsThroughAPerturbation) {
  // Figs. 5.4-5.6: p = 1, q = 3 (dim 24) with M = 2 (6 DOF), the base held, a dome point
  // pushed and released in the first 2 s: |s - s*| and the Hausdorff distance both end
  // under 5 % of their first values (2.4 % and 3.3 % here, at 5.85 s).
  test::MemoryLog log;
  const RunSummary s = run_example("fig5_4_hemisphere_spherical_fourier_2_tools.yaml", nullptr, &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.feature_dimension, 24);
  EXPECT_EQ(s.max_rank, 6);
  EXPECT_LE(s.final_feature_error, 0.05 * s.initial_feature_error);
  EXPECT_LT(s.final_hausdorff_m, 0.05 * s.initial_hausdorff_m);
  // The perturbation sets the error back: higher at 1.5 s than at 1.0 s.
  const auto at = [&](double t) { return log.records.at(static_cast<size_t>(std::lround(t / 0.03))).feature_error; };
  EXPECT_GT(at(1.5), at(1.0));
  // Without the polar margin the rest shape's node on the polar axis is refused at the
  // first measurement, before anything moves.
  CellConfig c;
  run_example("fig5_4_hemisphere_spherical_fourier_2_tools.yaml", &c);
  c.features.polar_margin = 0;
  const RunSummary refused = test::run_cell(c);
  EXPECT_EQ(refused.periods, 0);
  EXPECT_THAT(refused.end_reason,
              ::testing::AllOf(::testing::HasSubstr("polar axis"), ::testing::HasSubstr("features.polar_margin")));
}

TEST(ShapeServoing, TheHemisphereReachesItsTaughtSurfaceByItsSphericalFourierDescriptors) {
  // p = 1, q = 3 (dim 24) with M = 3: |s - s*| under 5 %, the surface within 10 % of its
  // first Hausdorff distance (8 % here).
  const RunSummary s = run_example("fig5_4_hemisphere_spherical_fourier_3_tools.yaml");
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.feature_dimension, 24);
  EXPECT_LE(s.final_feature_error, 0.05 * s.initial_feature_error);
  EXPECT_LT(s.final_hausdorff_m, 0.1 * s.initial_hausdorff_m);
}

TEST(ShapeServoing, ShapeConfigsThatCannotWorkFailBeforeAnythingMoves) {
  CellConfig c;
  run_example("fig5_2_disc_contour_fourier_p6.yaml", &c);
  CellConfig few = c;
  few.features.count = 10;  // 10 points cannot give 13 coefficients
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(few); }, {"features", "10 contour points"});
  CellConfig block = CellConfig::thesis_default();
  block.features.type = "contour_fourier";
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(block); }, {"contour_fourier", "planar"});
  CellConfig offsets = c;
  offsets.target.mode = "offset";
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(offsets); }, {"target.mode", "teach", "surface"});
  test::expect_throw_with<std::invalid_argument>(
      [] { parse_config("features: {select: surface}\ntarget: {mode: offset, offsets: [[0, 0, 0]]}\n"); },
      {"target.mode", "teach"});
}

}  // namespace
}  // namespace msm
