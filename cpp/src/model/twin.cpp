#include "msm/model/twin.hpp"

#include <cmath>

#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"

namespace msm {

ModelTwin::ModelTwin(std::shared_ptr<const Model> model, const ControlClock& clock)
    : model_(detail::not_null(std::move(model), "ModelTwin: no model")),
      clock_(clock),
      data_(*model_),
      last_command_(Eigen::Matrix3Xd::Zero(3, model_->num_manipulated())) {
  MSM_CHECK_ARG(std::abs(model_->dt() - clock_.model_dt()) <= 1e-12 * clock_.model_dt(), "ModelTwin: the model's dt (",
                model_->dt(), " s) is not the clock's model step (", clock_.model_dt(), " s = controller.dt / ",
                clock_.model_substeps(), ")");
}

Eigen::Matrix3Xd ModelTwin::positions(const std::vector<int>& nodes) const {
  Eigen::Matrix3Xd p(3, nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) {
    MSM_CHECK_ARG(nodes[k] >= 0 && nodes[k] < model_->num_nodes(), "ModelTwin.positions: node ", nodes[k],
                  " out of range [0, ", model_->num_nodes(), ")");
    p.col(k) = data_.x.col(nodes[k]);
  }
  return p;
}

void ModelTwin::set_constraint_forces(const Eigen::Ref<const Eigen::Matrix3Xd>& f) { data_.set_external_force(f); }

void ModelTwin::advance(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  MSM_CHECK_SIZE("ModelTwin.advance u", u.rows(), u.cols(), 3, num_tools());
  msm::advance(*model_, data_, u, clock_.model_steps());
  last_command_ = u;
}

void ModelTwin::set_model(std::shared_ptr<const Model> model) {
  MSM_CHECK_ARG(model != nullptr, "ModelTwin.set_model: no model");
  MSM_CHECK_ARG(model->num_nodes() == model_->num_nodes() && model->num_springs() == model_->num_springs(),
                "ModelTwin.set_model: the new model has ", model->num_nodes(), " nodes and ", model->num_springs(),
                " springs, the twin's ", model_->num_nodes(), " and ", model_->num_springs());
  MSM_CHECK_ARG(model->manipulated() == model_->manipulated() && model->fixed() == model_->fixed(),
                "ModelTwin.set_model: the new model's tools or fixed nodes are not the twin's");
  MSM_CHECK_ARG(model->dt() == model_->dt(), "ModelTwin.set_model: the new model steps at dt = ", model->dt(),
                " s, the twin's clock at ", model_->dt(), " s");
  model_ = std::move(model);
}

void ModelTwin::set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                          const Eigen::Ref<const Eigen::Matrix3Xd>& x_prev) {
  data_.set_state(x, x_prev);
}

void ModelTwin::settle(double seconds) {
  MSM_CHECK_ARG(std::isfinite(seconds) && seconds >= 0, "ModelTwin.settle: seconds must be >= 0, got ", seconds);
  reset();
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, num_tools());
  for (int left = static_cast<int>(std::lround(seconds / model_->dt())); left > 0; left -= 100) {
    throw_if_stopped("model settle");
    msm::advance(*model_, data_, still, std::min(left, 100));
  }
  rest_x_ = data_.x;
  rest_x_prev_ = data_.x_prev;
  reset();
}

void ModelTwin::reset() {
  data_.reset(*model_);
  if (rest_x_.size() > 0) data_.set_state(rest_x_, rest_x_prev_);
  last_command_.setZero();
}

}  // namespace msm
