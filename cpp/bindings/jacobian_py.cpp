// Bindings of the jacobian box: A and b of (3.69), three ways.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "msm/jacobian/deformation_jacobian.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_jacobian(py::module_& m) {
  py::class_<JacobianOptions>(m, "JacobianOptions", R"doc(Options of the Jacobian computations.

rho: model sub-steps per control period; locality: skip nodes the tools' influence cannot
reach (tangent, exact); fd_velocity: finite-difference step in m/s; num_threads: tangent
threads (each propagates a share of the columns).)doc")
      .def(py::init([](int rho, bool locality, double fd_velocity, int num_threads) {
             return JacobianOptions{rho, locality, fd_velocity, num_threads};
           }),
           py::arg("rho") = 20, py::arg("locality") = true, py::arg("fd_velocity") = 1e-5, py::arg("num_threads") = 1)
      .def_readwrite("rho", &JacobianOptions::rho)
      .def_readwrite("locality", &JacobianOptions::locality)
      .def_readwrite("fd_velocity", &JacobianOptions::fd_velocity)
      .def_readwrite("num_threads", &JacobianOptions::num_threads);

  py::class_<DeformationJacobian>(m, "DeformationJacobian", R"doc(A and b of (3.69) for one control period.

A: (dim*Q, dim*M) numpy array (copy), dimensionless: rows (x, y[, z]) per node of
interest, columns per tool. b: (dim*Q,) m/s, the free-response velocity (3.68).)doc")
      .def_readonly("A", &DeformationJacobian::A)
      .def_readonly("b", &DeformationJacobian::b);

  py::class_<JacobianDiagnostics>(m, "JacobianDiagnostics", "Singular values (descending), rank, condition number.")
      .def_readonly("singular_values", &JacobianDiagnostics::singular_values)
      .def_readonly("rank", &JacobianDiagnostics::rank)
      .def_readonly("condition_number", &JacobianDiagnostics::condition_number);
  m.def(
      "diagnose", [](const Eigen::MatrixXd& A, double rel_tol) { return diagnose(A, rel_tol); }, py::arg("A"),
      py::arg("rel_tol") = 1e-9, "Rank = number of singular values above rel_tol * the largest.");

  // keep_alive<1, 2>: the object holds a reference to the Model, which must outlive it.
  py::class_<TangentJacobian>(m, "TangentJacobian", R"doc(Tangent-rollout A and b with preallocated buffers.

TangentJacobian(model, nodes, options=JacobianOptions()); ``compute(data)`` returns a
DeformationJacobian (copies) and releases the GIL. Keeps ``model`` alive.)doc")
      .def(py::init<const Model&, std::vector<int>, JacobianOptions>(), py::arg("model"), py::arg("nodes"),
           py::arg_v("options", JacobianOptions{}, "JacobianOptions()"), py::keep_alive<1, 2>())
      .def(
          "compute",
          [](TangentJacobian& t, const Data& d) {
            py::gil_scoped_release release;
            return t.compute(d);  // copied out
          },
          py::arg("data"))
      .def_property_readonly("nodes", &TangentJacobian::nodes)
      .def_property_readonly("work_fraction", &TangentJacobian::work_fraction);

  // The one-shot A and b, each by its method, all with the same arguments.
  struct OneShot {
    const char* name;
    DeformationJacobian (*compute)(const Model&, const Data&, const std::vector<int>&, const JacobianOptions&);
    const char* doc;
  };
  for (const OneShot& f :
       {OneShot{"jacobian_tangent", &jacobian_tangent,
                "A and b by the tangent rollout (the fast default); releases the GIL."},
        OneShot{"jacobian_finite_difference", &jacobian_finite_difference,
                "A by central differences of the nonlinear rollout, b by the free rollout; releases the GIL."}})
    m.def(f.name, f.compute, py::arg("model"), py::arg("data"), py::arg("nodes"),
          py::arg_v("options", JacobianOptions{}, "JacobianOptions()"), py::call_guard<py::gil_scoped_release>(),
          f.doc);
  py::class_<TableContact>(m, "TableContact", R"doc(Which free nodes the quasi-static response holds on the
table: within ``band`` m above it (0: touching it) and pressed into it by at least ``load``
times their weight (-inf: no load asked). ``TableContact.touching()`` is the default,
``TableContact.bearing()`` the hovering nodes that carry load (docs/comparison.md).)doc")
      .def(py::init<>())
      .def_readwrite("band", &TableContact::band, "m above the table (0: touching it, within 1e-9 m)")
      .def_readwrite("load", &TableContact::load, "times the node's weight (-inf: no load asked)")
      .def_static("touching", &TableContact::touching)
      .def_static("bearing", &TableContact::bearing)
      .def("__repr__", [](const TableContact& c) {
        return "TableContact(band=" + std::to_string(c.band) + ", load=" + std::to_string(c.load) + ")";
      });
  m.def(
      "resting_on_table",
      [](const Model& model, const DoubleArray& x, const TableContact& rule) {
        const std::vector<unsigned char> on =
            resting_on_table(model, to_columns<Eigen::Matrix3Xd>(x, model.num_nodes(), "resting_on_table x"), rule);
        return std::vector<bool>(on.begin(), on.end());
      },
      py::arg("model"), py::arg("x"), py::arg_v("rule", TableContact{}, "TableContact.touching()"),
      "One flag per node of positions x (N, 3): the free nodes the quasi-static response holds on the table "
      "(empty without a table).");
  m.def(
      "jacobian_quasi_static",
      [](const Model& model, const Data& d, const std::vector<int>& nodes, bool psd, const TableContact& contact) {
        py::gil_scoped_release release;
        return jacobian_quasi_static(model, d, nodes, psd, nullptr, contact);
      },
      py::arg("model"), py::arg("data"), py::arg("nodes"), py::arg("psd") = true,
      py::arg_v("contact", TableContact{}, "TableContact.touching()"),
      "A's limit over a long prediction: the quasi-static response of the nodes to the tools (no b); releases the "
      "GIL.");

  py::class_<PropagationRecursion>(m, "PropagationRecursion", R"doc(The thesis's literal recursion (3.45)-(3.49).

PropagationRecursion(model, data, nodes, rho, history_periods=-1): ``data`` must be at rest.
``advance(data, u)`` runs one control period with u (M, 3) m/s; ``compute(data)`` gives A
and b; b sums the last ``history_periods`` periods (-1: all). Keeps ``model`` alive.)doc")
      .def(py::init<const Model&, const Data&, std::vector<int>, int, int>(), py::arg("model"), py::arg("data"),
           py::arg("nodes"), py::arg("rho"), py::arg("history_periods") = -1, py::keep_alive<1, 2>())
      .def(
          "advance",
          [](PropagationRecursion& r, Data& d, const DoubleArray& u) {
            const auto uu = tool_velocities(u, static_cast<int>(u.ndim() == 2 ? u.shape(0) : 0));
            py::gil_scoped_release release;
            r.advance(d, uu);
          },
          py::arg("data"), py::arg("u"))
      .def("compute", &PropagationRecursion::compute, py::arg("data"), py::call_guard<py::gil_scoped_release>())
      .def("gamma", &PropagationRecursion::gamma, py::arg("node"), py::arg("tool"), py::arg("q"),
           "gamma^(q)_{node, tool} now (3, 3): d x_node / d Delta_tool(q).")
      .def_property_readonly("steps", &PropagationRecursion::steps);
}

}  // namespace msm::py_bind
