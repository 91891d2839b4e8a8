// Bindings of the model box: meshes, parameters, Model, Data, stepping and queries.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/model/mesh.hpp"
#include "msm/model/model.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_model(py::module_& m) {
  py::register_exception<DivergenceError>(m, "DivergenceError", PyExc_RuntimeError);

  // ---- Mesh ------------------------------------------------------------------------------
  py::class_<Mesh>(m, "Mesh", R"doc(Geometry and topology of an object (SI units).

Arrays are read-only views into the mesh, kept alive by it: ``nodes`` (N, 3) rest
positions in m; ``springs`` (S, 2), ``tetrahedra`` (T, 4), ``triangles`` (F, 3),
``contour`` (E, 2) node indices. Planar meshes (dim 2) lie in z = 0, chains (dim 1) on x.
Build one with the ``make_*`` functions, ``mesh_from_*`` or ``read_tetgen``.)doc")
      .def_property_readonly("dim", [](const Mesh& s) { return s.dim; })
      .def_property_readonly("num_nodes", &Mesh::num_nodes)
      .def_property_readonly("num_springs", &Mesh::num_springs)
      .def_property_readonly("nodes",
                             [](py::object self) { return from_columns(self.cast<const Mesh&>().nodes, self); })
      .def_property_readonly("springs",
                             [](py::object self) { return from_columns(self.cast<const Mesh&>().springs, self); })
      .def_property_readonly("tetrahedra",
                             [](py::object self) { return from_columns(self.cast<const Mesh&>().tetrahedra, self); })
      .def_property_readonly("triangles",
                             [](py::object self) { return from_columns(self.cast<const Mesh&>().triangles, self); })
      .def_property_readonly("contour",
                             [](py::object self) { return from_columns(self.cast<const Mesh&>().contour, self); })
      .def_property_readonly(
          "surface_nodes", [](const Mesh& s) { return s.surface_nodes; },
          "Sorted indices of the surface (3D), contour (2D) or end (1D) nodes (a copy).")
      .def("__repr__", [](const Mesh& s) {
        return "<msmpy.Mesh dim=" + std::to_string(s.dim) + " nodes=" + std::to_string(s.num_nodes()) +
               " springs=" + std::to_string(s.num_springs()) + ">";
      });

  m.def("make_chain", &make_chain, py::arg("num_nodes"), py::arg("length"),
        "1D chain of ``num_nodes`` nodes on the x axis from 0 to ``length`` (m).");
  m.def("make_disc", &make_disc, py::arg("radius"), py::arg("approx_nodes"),
        "Planar disc of ``radius`` (m) at the origin, about ``approx_nodes`` nodes on rings (the thesis's: 0.1, 256).");
  m.def(
      "make_block", [](const Eigen::Vector3d& size, int approx_nodes) { return make_block(size, approx_nodes); },
      py::arg("size"), py::arg("approx_nodes"),
      "Tetrahedral block [0, sx] x [0, sy] x [0, sz] (m), regular grid with 6 tetrahedra per cell, about "
      "``approx_nodes`` nodes (the thesis's: (0.125, 0.125, 0.0625) with 1542 or 7710).");
  m.def(
      "make_block_grid",
      [](const Eigen::Vector3d& size, int nx, int ny, int nz) { return make_block_grid(size, nx, ny, nz); },
      py::arg("size"), py::arg("nx"), py::arg("ny"), py::arg("nz"), "Block with nx x ny x nz grid nodes.");
  m.def("make_hemisphere", &make_hemisphere, py::arg("radius"), py::arg("approx_nodes"),
        "Solid hemisphere of ``radius`` (m), flat face on z = 0, meshed by TetGen.");
  m.def(
      "mesh_from_tetrahedra",
      [](const DoubleArray& nodes, const py::array& tetrahedra) {
        return mesh_from_tetrahedra(
            to_columns<Eigen::Matrix3Xd>(nodes, -1, "nodes"),
            to_columns<Eigen::Matrix4Xi>(index_array(tetrahedra, "tetrahedra"), -1, "tetrahedra"));
      },
      py::arg("nodes"), py::arg("tetrahedra"),
      "Volumetric mesh from nodes (N, 3) in m and tetrahedra (T, 4) node indices; validated. Either consistent\n"
      "orientation is accepted (all negatively oriented tetrahedra are flipped); mixed ones are an error.");
  m.def(
      "mesh_from_triangles",
      [](const DoubleArray& nodes, const py::array& triangles_in) {
        const IntArray triangles = index_array(triangles_in, "triangles");
        MSM_CHECK_ARG(nodes.ndim() == 2 && (nodes.shape(1) == 2 || nodes.shape(1) == 3),
                      "nodes: expected shape (N, 2) or (N, 3), got ", shape_of(nodes));
        Eigen::MatrixXd x = Eigen::Map<const Eigen::MatrixXd>(nodes.data(), nodes.shape(1), nodes.shape(0));
        return mesh_from_triangles(x, to_columns<Eigen::Matrix3Xi>(triangles, -1, "triangles"));
      },
      py::arg("nodes"), py::arg("triangles"),
      "Planar mesh from nodes (N, 2) or (N, 3) with z = 0, and triangles (F, 3).");
  m.def("read_tetgen", &read_tetgen, py::arg("stem"), "Reads TetGen ``<stem>.node`` and ``<stem>.ele``.");
  m.def("write_tetgen", &write_tetgen, py::arg("mesh"), py::arg("stem"), "Writes TetGen ``<stem>.node/.ele``.");
  m.def(
      "read_points", [](const std::string& path) { return from_columns(read_points(path)); }, py::arg("path"),
      "Points (K, 3) m from a text file (x y z per line; spaces, commas or tabs; '#' comments) or a TetGen .node\n"
      "file; errors name the file and line. A desired shape for target.mode file.");
  m.def(
      "write_points",
      [](const DoubleArray& points, const std::string& path) {
        write_points(to_columns<Eigen::Matrix3Xd>(points, -1, "points (K, 3)"), path);
      },
      py::arg("points"), py::arg("path"),
      "Writes points (K, 3) m as a text file that read_points and target.file read.");
  m.def("validate", &validate, py::arg("mesh"), "Raises ValueError naming the first bad element, if any.");
  m.def("hop_distances", &hop_distances, py::arg("mesh"), py::arg("sources"),
        "Springs between each node and the nearest source node (list of N ints; -1 if unreachable).");
  m.def(
      "nearest_node", [](const Mesh& mesh, const Eigen::Vector3d& p) { return nearest_node(mesh, p); }, py::arg("mesh"),
      py::arg("point"), "Index of the rest node nearest to ``point`` (m).");

  // ---- parameters --------------------------------------------------------------------------
  py::class_<TablePlane>(m, "TablePlane",
                         "Support plane z = height (m); friction in [0, 1] scales the tangential slip.")
      .def(py::init([](double height, double friction) {
             return TablePlane{height, friction};
           }),
           py::arg("height") = 0.0, py::arg("friction") = 0.5)
      .def_readwrite("height", &TablePlane::height)
      .def_readwrite("friction", &TablePlane::friction);

  def_keys(py::class_<ModelParams>(m, "ModelParams", R"doc(Physical and numerical parameters (defaults: the thesis's
sparse 3D block, sec. 3.2.1.1). dt (s), mass (kg per node) or masses (N,), stiffness
(kx, ky, kz) in N/m or spring_stiffness (S, 3) per spring, damping D_v (N s/m), gravity
(m/s^2), table (TablePlane or None), max_stretch (divergence guard, L / l0).)doc"))
      .def(py::init<>())
      .def(py::init([](py::kwargs kw) {
        ModelParams p;
        py::object o = py::cast(&p, py::return_value_policy::reference);
        for (auto item : kw) o.attr(item.first) = item.second;  // unknown names raise AttributeError
        return p;
      }))
      .def_readwrite("dt", &ModelParams::dt, "the integration step, s")
      .def_readwrite("masses", &ModelParams::masses)
      .def_property(
          "stiffness", [](const ModelParams& p) { return p.stiffness; },
          [](ModelParams& p, const py::object& k) {
            if (py::isinstance<py::float_>(k) || py::isinstance<py::int_>(k)) {
              const double v = k.cast<double>();
              MSM_CHECK_ARG(std::isfinite(v) && v > 0, "stiffness must be > 0 N/m, got ", v);
              p.stiffness = Eigen::Vector3d::Constant(v);
            } else {
              p.stiffness = k.cast<Eigen::Vector3d>();
            }
          },
          "(kx, ky, kz) of every spring in N/m; a number sets all three (as in YAML)")
      .def_property(
          "spring_stiffness", [](const ModelParams& p) { return from_columns(p.spring_stiffness); },
          [](ModelParams& p, const DoubleArray& k) {
            p.spring_stiffness = to_columns<Eigen::Matrix3Xd>(k, -1, "spring_stiffness");
          })
      .def_property(
          "spring_dampings", [](const ModelParams& p) { return Eigen::VectorXd(p.spring_dampings); },
          [](ModelParams& p, const Eigen::VectorXd& c) { p.spring_dampings = c; },
          "optional per-spring c (S,) in N s/m, mesh order (empty: spring_damping for all)")
      .def_readwrite("table", &ModelParams::table)
      .def_static("thesis_sparse", &ModelParams::thesis_sparse, "m = 0.35 g, k = 13 N/m, D = 0.13 N s/m")
      .def_static("thesis_dense", &ModelParams::thesis_dense,
                  "m = 0.07 g, k = 8 N/m, D = 0.05 N s/m (unstable at dt = 1.5 ms on a tetrahedral block)");
  m.def("critical_damping", &critical_damping, py::arg("mass"), py::arg("k_max"),
        "Damping rule (4.4): 2 sqrt(m k_max).");

  py::class_<StabilityReport>(m, "StabilityReport", "Linear stability of the explicit scheme at rest.")
      .def_readonly("lambda_max", &StabilityReport::lambda_max, "largest eigenvalue of M^-1 K, 1/s^2")
      .def_readonly("h", &StabilityReport::h, "dt^2 lambda_max")
      .def_readonly("h_limit", &StabilityReport::h_limit, "2 (2 - dt D/m)")
      .def_readonly("damping_ratio", &StabilityReport::damping_ratio, "dt D / m (< 2)")
      .def_readonly("max_stable_dt", &StabilityReport::max_stable_dt, "s, with a 10 % margin")
      .def_readonly("stable", &StabilityReport::stable);
  m.def("analyse_stability", &analyse_stability, py::arg("mesh"), py::arg("params"));
  m.def("max_stable_time_step", &max_stable_time_step, py::arg("mesh"), py::arg("params"));
  m.def("stable_substeps", &stable_substeps, py::arg("mesh"), py::arg("params"), py::arg("dt"),
        "Sub-steps n >= 1 making dt / n stable (use ControlClock(dt, rho, n) and params.dt = dt / n).");

  // ---- Model and Data ----------------------------------------------------------------------
  py::class_<Model, std::shared_ptr<Model>>(m, "Model", R"doc(Immutable mass-spring model (thesis ch. 3).

Model(mesh, params=ModelParams(), manipulated=[], fixed=[]): ``manipulated`` nodes are
driven by tool velocities, ``fixed`` nodes never move. Raises ValueError for bad input,
including an unstable dt (with the largest stable dt in the message).)doc")
      .def(py::init<Mesh, ModelParams, std::vector<int>, std::vector<int>>(), py::arg("mesh"),
           py::arg_v("params", ModelParams{}, "ModelParams()"), py::arg("manipulated") = std::vector<int>{},
           py::arg("fixed") = std::vector<int>{})
      .def_property_readonly("mesh", &Model::mesh, py::return_value_policy::reference_internal)
      .def_property_readonly("params", &Model::params, py::return_value_policy::copy)
      .def_property_readonly("dim", &Model::dim)
      .def_property_readonly("num_nodes", &Model::num_nodes)
      .def_property_readonly("num_springs", &Model::num_springs)
      .def_property_readonly("num_manipulated", &Model::num_manipulated)
      .def_property_readonly("dt", &Model::dt)
      .def_property_readonly("manipulated", &Model::manipulated)
      .def_property_readonly("fixed", &Model::fixed)
      .def_property_readonly("stability", &Model::stability);

  py::class_<Data>(m, "Data", R"doc(Mutable state of one simulation of a Model.

``x`` and ``x_prev`` are read-only (N, 3) views (m) kept alive by the Data; change them with
``set_state``. ``external_force`` (N, 3) N is held constant until replaced (the constraint
forces f_c of (4.6)).)doc")
      .def(py::init<const Model&>(), py::arg("model"))
      .def_property_readonly("x", [](py::object self) { return from_columns(self.cast<const Data&>().x, self); })
      .def_property_readonly("x_prev",
                             [](py::object self) { return from_columns(self.cast<const Data&>().x_prev, self); })
      .def_property_readonly(
          "external_force",
          [](py::object self) { return from_columns(self.cast<const Data&>().external_force(), self); })
      .def_readonly("time", &Data::time, "s")
      .def_readonly("steps", &Data::steps)
      .def(
          "set_state",
          [](Data& d, const DoubleArray& x, const DoubleArray& x_prev) {
            d.set_state(to_columns<Eigen::Matrix3Xd>(x, d.x.cols(), "x"),
                        to_columns<Eigen::Matrix3Xd>(x_prev, d.x.cols(), "x_prev"));
          },
          py::arg("x"), py::arg("x_prev"), "Positions and previous positions, (N, 3) m each (copied).")
      .def(
          "set_external_force",
          [](Data& d, const DoubleArray& f) {
            d.set_external_force(to_columns<Eigen::Matrix3Xd>(f, d.x.cols(), "external_force"));
          },
          py::arg("force"), "External forces (N, 3) in N, held until replaced (copied).")
      .def("reset", &Data::reset, py::arg("model"), "Back to the rest shape, at rest.")
      .def(
          "copy", [](const Data& d) { return Data(d); }, "An independent copy of the state.");

  m.def(
      "step",
      [](const Model& model, Data& data, const DoubleArray& u) {
        step(model, data, tool_velocities(u, model.num_manipulated()));
      },
      py::arg("model"), py::arg("data"), py::arg("u"),
      "One step of (3.3). u: (M, 3) tool velocities in m/s. Raises DivergenceError (state kept) on blow-up.");
  m.def(
      "advance",
      [](const Model& model, Data& data, const DoubleArray& u, int n) {
        const auto uu = tool_velocities(u, model.num_manipulated());
        py::gil_scoped_release release;
        advance(model, data, uu, n);
      },
      py::arg("model"), py::arg("data"), py::arg("u"), py::arg("n"),
      "``n`` steps with u (M, 3) m/s held constant; releases the GIL.");
  m.def(
      "spring_forces",
      [](const Model& model, const DoubleArray& x) {
        return from_columns(spring_forces(model, to_columns<Eigen::Matrix3Xd>(x, model.num_nodes(), "x")));
      },
      py::arg("model"), py::arg("x"), "Spring forces (3.2) at positions x (N, 3) m: (N, 3) N.");
  m.def(
      "velocities", [](const Model& model, const Data& d) { return from_columns(velocities(model, d)); },
      py::arg("model"), py::arg("data"), "(x - x_prev) / dt, (N, 3) m/s.");
  m.def("kinetic_energy", &kinetic_energy, py::arg("model"), py::arg("data"), "J");
  m.def(
      "elastic_energy", [](const Model& model, const Data& d) { return elastic_energy(model, d.x); }, py::arg("model"),
      py::arg("data"), "J (exact for isotropic springs)");
  m.def(
      "max_stretch_ratio", [](const Model& model, const Data& d) { return max_stretch_ratio(model, d.x); },
      py::arg("model"), py::arg("data"), "largest L / l0");
  m.def(
      "reaction_forces", [](const Model& model, const Data& d) { return from_columns(reaction_forces(model, d)); },
      py::arg("model"), py::arg("data"), "Force of the object on each tool, (M, 3) N.");
}

}  // namespace msm::py_bind
