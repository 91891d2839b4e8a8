#pragma once
/// @file The model twin: the controller's MSM running beside the object (thesis 3.1.3,
/// 4.1.3). Owned by the cell; features and controllers read it (const), perception corrects
/// it with constraint forces f_c (4.6)-(4.7), and the cell advances it every period with
/// the commands the robots really received.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "msm/core/clock.hpp"
#include "msm/model/model.hpp"
#include "msm/model/stiffness.hpp"

namespace msm {

class ModelTwin {
 public:
  /// `model`: the tools are its manipulated nodes, in tool order. Its time step must be
  /// clock.model_dt() (the twin advances clock.model_steps() steps per period).
  ModelTwin(std::shared_ptr<const Model> model, const ControlClock& clock);

  const Model& model() const { return *model_; }
  std::shared_ptr<const Model> model_ptr() const { return model_; }
  const Data& data() const { return data_; }
  const ControlClock& clock() const { return clock_; }
  int num_tools() const { return model_->num_manipulated(); }
  /// Twin steps per control period (clock.model_steps()).
  int steps_per_period() const { return clock_.model_steps(); }

  /// Positions of `nodes` (3 x K, m).
  Eigen::Matrix3Xd positions(const std::vector<int>& nodes) const;
  /// The command applied over the last period (3 x M, m/s; zero before the first).
  const Eigen::Matrix3Xd& last_command() const { return last_command_; }
  /// Constraint forces f_c (4.6)-(4.7), N, 3 x N, held until replaced. Checked: size and
  /// finiteness (the message names the node).
  void set_constraint_forces(const Eigen::Ref<const Eigen::Matrix3Xd>& f);
  const Eigen::Matrix3Xd& constraint_forces() const { return data_.external_force(); }
  /// One control period with the tools at velocity `u` (3 x M, m/s). Throws
  /// DivergenceError (state as before) if the twin diverges.
  void advance(const Eigen::Ref<const Eigen::Matrix3Xd>& u);
  /// Replaces the model by one of other parameters on the same mesh, tools, fixed nodes and
  /// time step (the online identification's), keeping the state, the constraint forces and
  /// the rest. Throws std::invalid_argument naming what differs.
  void set_model(std::shared_ptr<const Model> model);
  /// Sets the twin's state (positions and previous positions), e.g. from tracking.
  void set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Eigen::Ref<const Eigen::Matrix3Xd>& x_prev);
  /// Lets the twin settle for `seconds` with the tools still (under the model's gravity and
  /// table) and makes that state its rest: what reset() returns to. Time stays at 0.
  void settle(double seconds);
  /// The owner of the twin's quasi-static response (its stiffness's pattern, analysed once
  /// for the mesh, and the last factorisation), shared by the controller's quasi-static A and
  /// the projection on the markers. A cache: using it from a const twin changes no result.
  QuasiStaticSolver& quasi_static() const { return *quasi_static_; }
  /// Back to the rest state (the mesh's, or the settled one), no constraint force, no command.
  void reset();

 private:
  std::shared_ptr<const Model> model_;
  ControlClock clock_;
  Data data_;
  Eigen::Matrix3Xd last_command_;
  Eigen::Matrix3Xd rest_x_, rest_x_prev_;  ///< empty: the mesh's rest shape
  std::shared_ptr<QuasiStaticSolver> quasi_static_ = std::make_shared<QuasiStaticSolver>();
};

}  // namespace msm
