// Bindings of the controllers: the Controller base (subclassable from Python), the PA (3.70), the MPC, the baselines.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <chrono>

#include "keys_py.hpp"
#include "msm/controller/baselines.hpp"
#include "msm/controller/controller.hpp"
#include "msm/controller/mpc.hpp"
#include "msm/core/check.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

namespace {

class PyController : public Controller, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    return python_result<std::string, Controller>(this, "Controller", "name", "str");
  }
  int num_tools() const override { return python_result<int, Controller>(this, "Controller", "num_tools", "int"); }
  int dimension() const override { return python_result<int, Controller>(this, "Controller", "dimension", "int"); }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override {
    py::gil_scoped_acquire gil;
    const py::object r =
        call_override<Controller>(this, "Controller", "update", Eigen::VectorXd(s), Eigen::VectorXd(s_star),
                                  py::cast(&twin, py::return_value_policy::reference), t);
    return points_result(r, num_tools(), "Controller", "update");
  }
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override {
    py::gil_scoped_acquire gil;
    if (py::get_override(static_cast<const Controller*>(this), "applied"))
      call_override<Controller>(this, "Controller", "applied", from_columns(Eigen::Matrix3Xd(u)));
  }
};

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<QpReport>(m, "QpReport", R"doc(One period's QP (controller mpc): status (qp_status_name),
iterations, active inequality rows, solve_time_s, predict_time_s, slack (stretch m, force N,
workspace m), predicted_error.)doc")
      .def_readonly("status", &QpReport::status)
      .def_property_readonly("status_name", [](const QpReport& r) { return std::string(qp_status_name(r.status)); })
      .def_readonly("iterations", &QpReport::iterations)
      .def_readonly("active", &QpReport::active)
      .def_readonly("solve_time_s", &QpReport::solve_time_s)
      .def_readonly("predict_time_s", &QpReport::predict_time_s)
      .def_property_readonly(
          "slack",
          [](const QpReport& r) {
            return py::dict(py::arg("stretch") = r.slack[0], py::arg("force") = r.slack[1],
                            py::arg("workspace") = r.slack[2]);
          },
          "the soft constraints' slack by name: stretch (m), force (N), workspace (m)")
      .def_readonly("predicted_error", &QpReport::predicted_error);
  py::class_<ControllerDiagnostics>(
      m, "ControllerDiagnostics",
      "rank, sigma_min, condition of A_s; the PA's gain (held or not); A_pinv used; qp (mpc).")
      .def_readonly("rank", &ControllerDiagnostics::rank)
      .def_readonly("sigma_min", &ControllerDiagnostics::sigma_min)
      .def_readonly("condition", &ControllerDiagnostics::condition)
      .def_readonly("gain", &ControllerDiagnostics::gain, "the PA's lambda of this period, 1/s (NaN: others)")
      .def_readonly("gain_held", &ControllerDiagnostics::gain_held,
                    "the PA's gain guard held lambda at controller.gain where its schedule rose")
      .def_readonly("A_pinv", &ControllerDiagnostics::A_pinv)
      .def_readonly("qp", &ControllerDiagnostics::qp, "a QP-solving controller's report (None otherwise)");
  py::class_<Controller, PyController, py::smart_holder>(m, "Controller", R"doc(Base class of a controller.

Implement name(), num_tools(), dimension() (size of s) and update(s, s_star, twin, t) ->
(M, 3) tool velocities in m/s; optionally applied(u) (what the robots received).)doc")
      .def(py::init<>())
      .def("name", &Controller::name)
      .def("num_tools", &Controller::num_tools)
      .def("dimension", &Controller::dimension)
      .def(
          "update",
          [](Controller& c, const Eigen::VectorXd& s, const Eigen::VectorXd& s_star, const ModelTwin& twin, double t) {
            Eigen::Matrix3Xd u;
            {
              py::gil_scoped_release release;
              u = c.update(s, s_star, twin, t);
            }
            return from_columns(u);
          },
          py::arg("s"), py::arg("s_star"), py::arg("twin"), py::arg("t") = 0.0,
          "(M, 3) tool velocities, m/s, for the coming period")
      .def(
          "applied", [](Controller& c, const DoubleArray& u) { c.applied(tool_velocities(u, c.num_tools())); },
          py::arg("u"))
      .def("diagnostics", &Controller::diagnostics);
  def_keys(py::class_<PAOptions>(m, "PAOptions", R"doc(Options of the proposed approach (3.70): gain lambda (1/s),
feedforward (-A^+ b), pinv_damping mu, pinv_rel_tol, locality, threads, finite_difference,
fd_velocity (m/s), prediction_periods (1: the thesis's (3.70)), quasi_static (A = the twin's
quasi-static response), energy_weight (the damped inverse weighted by the elastic energy a
command stores). PAOptions(gain=0.7, ...).)doc"))
      .def(kwargs_init<PAOptions>())
      .def_readwrite("pinv_rel_tol", &PAOptions::pinv_rel_tol)
      .def_readwrite("finite_difference", &PAOptions::finite_difference)
      .def_readwrite("fd_velocity", &PAOptions::fd_velocity)
      .def_readwrite("table_contact", &PAOptions::table_contact,
                     "quasi_static: the twin's nodes its A holds on the table (TableContact)");
  py::class_<ProposedController, Controller, py::smart_holder>(m, "ProposedController", R"doc(The proposed
approach (3.70)/(5.10): u = -lambda A_s^+ (s - s*) - A_s^+ b_s with A and b of the twin.
ProposedController(model, feature, clock, options); update(s, s_star, twin, t).)doc")
      .def(py::init<std::shared_ptr<const Model>, std::shared_ptr<const Feature>, const ControlClock&, PAOptions>(),
           py::arg("model"), py::arg("feature"), py::arg_v("clock", ControlClock(), "ControlClock()"),
           py::arg_v("options", PAOptions(), "PAOptions()"))
      .def_property_readonly("options", &ProposedController::options)
      .def_property_readonly(
          "A", [](const ProposedController& c) { return c.feature_jacobian().A; }, "A_s of the last update")
      .def_property_readonly(
          "b", [](const ProposedController& c) { return c.feature_jacobian().b; },
          "b_s of the last update (0 where the law does not use it: the quasi-static A without the feed-forward term)");
  def_keys(py::class_<MpcOptions>(m, "MpcOptions", R"doc(Options of the receding-horizon controller
(msm/controller/mpc.hpp): horizon H (periods), refresh (periods between step responses),
gain (the reference's rate, 1/s), reference, feedforward (the twin's free response),
terminal_weight, motion_weight, rate_weight, slack_weight, max_speed (m/s),
max_acceleration (m/s^2, 0: none), max_stretch (ratio, 0: none), max_force (N, 0: none),
workspace ((2, 3) min and max corners, or None), locality, max_iterations, tolerance,
quasi_static, table_contact, energy_weight (the prediction from the quasi-static response).
MpcOptions(horizon=10, ...). Checked when the controller is built.)doc"))
      .def(kwargs_init<MpcOptions>())
      .def_readwrite("gain", &MpcOptions::gain)
      .def_readwrite("feedforward", &MpcOptions::feedforward)
      .def_readwrite("max_speed", &MpcOptions::max_speed)
      .def_readwrite("max_acceleration", &MpcOptions::max_acceleration)
      .def_property(
          "workspace",
          [](const MpcOptions& o) -> py::object {
            if (o.workspace.cols() == 0) return py::none();
            return from_columns(Eigen::Matrix3Xd(o.workspace));
          },
          [](MpcOptions& o, const py::object& w) {
            if (w.is_none()) {
              o.workspace.resize(3, 0);
              return;
            }
            o.workspace = to_columns<Eigen::Matrix3Xd>(w.cast<DoubleArray>(), 2, "workspace (2, 3)");
          })
      .def_readwrite("locality", &MpcOptions::locality)
      .def_readwrite("quasi_static", &MpcOptions::quasi_static,
                     "predict from the twin's quasi-static response (the PA's A), no rollout")
      .def_readwrite("table_contact", &MpcOptions::table_contact,
                     "quasi_static: the twin's nodes its prediction holds on the table (TableContact)")
      .def_readwrite("energy_weight", &MpcOptions::energy_weight,
                     "quasi_static: the motion cost's metric I + energy_weight S / (tr S / 3M)");
  py::class_<MpcController, Controller, py::smart_holder>(m, "MpcController", R"doc(Receding horizon over the
twin (thesis 6.2.1.3): every period a QP over H periods of the twin's step response (or of its
quasi-static response, options.quasi_static) (proxsuite),
speed / acceleration bounds hard, workspace / stretch / force soft with named slack; the first
period applied. MpcController(model, feature, clock, options); update(s, s_star, twin, t) as the
PA's, then applied(u) with what the robots received; diagnostics().qp, plan, predicted.)doc")
      .def(py::init<std::shared_ptr<const Model>, std::shared_ptr<const Feature>, const ControlClock&, MpcOptions>(),
           py::arg("model"), py::arg("feature"), py::arg_v("clock", ControlClock(), "ControlClock()"),
           py::arg_v("options", MpcOptions(), "MpcOptions()"))
      .def_property_readonly("options", &MpcController::options)
      .def_property_readonly("report", &MpcController::report, "the last QP's report")
      .def_property_readonly(
          "plan", [](const MpcController& c) { return Eigen::MatrixXd(c.plan().transpose()); },
          "the last plan: (H, dim M) tool velocities, m/s, period by period")
      .def_property_readonly(
          "predicted", [](const MpcController& c) { return Eigen::MatrixXd(c.predicted().transpose()); },
          "the feature the plan predicts: (H, dim s), s(1) .. s(H)")
      .def(
          "last_qp",
          [](const MpcController& c) {
            const MpcController::Problem& p = c.last_problem();
            return py::dict(py::arg("H") = p.H, py::arg("g") = p.g, py::arg("C") = p.C, py::arg("l") = p.l,
                            py::arg("u") = p.u, py::arg("lbox") = p.lbox, py::arg("ubox") = p.ubox);
          },
          "the last period's QP: 1/2 z'Hz + g'z, l <= Cz <= u, lbox <= z <= ubox (z in mm per period; +-1e20: no "
          "bound)");
  m.def("qp_status_name", &qp_status_name, py::arg("status"), "the name of a QpReport.status value");
  def_keys(
      py::class_<EstimatorOptions>(m, "EstimatorOptions", "Options of the model-free estimators (see baselines.hpp)."))
      .def(kwargs_init<EstimatorOptions>())
      .def_property(
          "kind",
          [](const EstimatorOptions& o) {
            return std::string(o.kind == EstimatorKind::kBroyden   ? "broyden"
                               : o.kind == EstimatorKind::kLocalLS ? "local_ls"
                                                                   : "wls");
          },
          [](EstimatorOptions& o, const std::string& k) {
            MSM_CHECK_ARG(k == "broyden" || k == "local_ls" || k == "wls",
                          "kind: expected broyden | local_ls | wls, got '", k, "'");
            o.kind = k == "broyden"    ? EstimatorKind::kBroyden
                     : k == "local_ls" ? EstimatorKind::kLocalLS
                                       : EstimatorKind::kWLS;
          })
      .def_readwrite("dim", &EstimatorOptions::dim)
      .def_readwrite("gain", &EstimatorOptions::gain)
      .def_readwrite("period", &EstimatorOptions::period)
      .def_readwrite("pinv_damping", &EstimatorOptions::pinv_damping);
  py::class_<EstimatedJacobianController, Controller, py::smart_holder>(
      m, "EstimatedJacobianController",
      "Broyden / local LS / WLS baselines: EstimatedJacobianController(num_tools, num_points, options).")
      .def(py::init<int, int, EstimatorOptions>(), py::arg("num_tools"), py::arg("num_points"), py::arg("options"))
      .def_property_readonly("jacobian", &EstimatedJacobianController::jacobian);
  def_keys(py::class_<PidOptions>(m, "PidOptions", "PID (4.8): kp (1/s), ki (1/s^2), kd, period (s), dim."))
      .def(kwargs_init<PidOptions>())
      .def_readwrite("period", &PidOptions::period)
      .def_readwrite("dim", &PidOptions::dim);
  py::class_<PidController, Controller, py::smart_holder>(m, "PidController",
                                                          "PidController(num_tools, num_points, options); needs M = Q.")
      .def(py::init<int, int, PidOptions>(), py::arg("num_tools"), py::arg("num_points"), py::arg("options"));
  m.def(
      "_time_controller_calls",
      [](std::shared_ptr<Controller> c, const Eigen::VectorXd& s, const Eigen::VectorXd& s_star, const ModelTwin& twin,
         int n) {
        MSM_CHECK_ARG(n >= 1, "n must be >= 1");
        py::gil_scoped_release release;  // as in run_loop: a Python stage takes the GIL back
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i) c->update(s, s_star, twin, 0.0);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
      },
      py::arg("controller"), py::arg("s"), py::arg("s_star"), py::arg("twin"), py::arg("n"),
      "Benchmark helper (bench/bench_stages.py): seconds per update() called from C++, as the loop calls it.");
  m.def("pseudo_inverse", &pseudo_inverse, py::arg("A"), py::arg("mu") = 0.0, py::arg("rel_tol") = 1e-6,
        "(damped) pseudo-inverse by SVD");
  m.def("weighted_damped_inverse", &weighted_damped_inverse, py::arg("A"), py::arg("mu"), py::arg("W"),
        "(A^T A + mu^2 W)^-1 A^T, W symmetric positive definite: the minimiser of |A u - r|^2 + mu^2 u^T W u");
}

}  // namespace msm::py_bind
