// Bindings of the features: the Feature base (subclassable from Python), points, Fourier descriptors, moments.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "msm/core/check.hpp"
#include "msm/features/feature.hpp"
#include "msm/features/shape.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

namespace {

class PyFeature : public Feature, public py::trampoline_self_life_support {
 public:
  std::string name() const override { return python_result<std::string, Feature>(this, "Feature", "name", "str"); }
  int dimension() const override { return python_result<int, Feature>(this, "Feature", "dimension", "int"); }
  int coords() const override { return python_result<int, Feature>(this, "Feature", "coords", "int"); }
  const std::vector<int>& nodes() const override {
    py::gil_scoped_acquire gil;
    nodes_ = cast_result<std::vector<int>>(call_override<Feature>(this, "Feature", "nodes"), "Feature", "nodes",
                                           "a list of node indices");
    return nodes_;
  }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    py::gil_scoped_acquire gil;
    return vector_result(call_override<Feature>(this, "Feature", "value", from_columns(Eigen::Matrix3Xd(x))), "value");
  }
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    py::gil_scoped_acquire gil;
    const py::object r = call_override<Feature>(this, "Feature", "jacobian", from_columns(Eigen::Matrix3Xd(x)));
    const Eigen::MatrixXd J = cast_result<Eigen::MatrixXd>(r, "Feature", "jacobian", "a 2-D array (dim s, coords*K)");
    const int d = dimension();
    if (J.rows() != d || J.cols() != coords() * x.cols())
      throw std::runtime_error("msmpy.Feature.jacobian() must return shape (" + std::to_string(d) + ", " +
                               std::to_string(coords() * x.cols()) + "), got (" + std::to_string(J.rows()) + ", " +
                               std::to_string(J.cols()) + ")");
    return J.sparseView();
  }
  Eigen::VectorXd measure(const Percept& p) const override {
    py::gil_scoped_acquire gil;
    return vector_result(call_override<Feature>(this, "Feature", "measure", p), "measure");
  }

 private:
  Eigen::VectorXd vector_result(const py::object& r, const char* method) const {
    const Eigen::VectorXd v = cast_result<Eigen::VectorXd>(r, "Feature", method, "a 1-D array of floats");
    if (v.size() != dimension())
      throw std::runtime_error(std::string("msmpy.Feature.") + method + "() must return " +
                               std::to_string(dimension()) + " values (dimension()), got " + std::to_string(v.size()));
    return v;
  }
  mutable std::vector<int> nodes_;
};

}  // namespace

void bind_features(py::module_& m) {
  py::class_<Feature, PyFeature, py::smart_holder>(m, "Feature",
                                                   R"doc(Base class of a feature s (ViSP's vpBasicFeature).

Implement name(), dimension(), coords() (2 or 3), nodes() (the twin's nodes s depends on),
value(x) with x (K, 3) the positions of nodes() -> (dim s,), jacobian(x) -> ds/dx
(dim s, coords*K), measure(percept) -> (dim s,). The controller's A_s = (ds/dx) A.)doc")
      .def(py::init<>())
      .def("name", &Feature::name)
      .def("dimension", &Feature::dimension)
      .def("coords", &Feature::coords)
      .def("nodes", &Feature::nodes)
      .def(
          "value",
          [](const Feature& f, const DoubleArray& x) {
            return Eigen::VectorXd(f.value(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")));
          },
          py::arg("x"))
      .def(
          "jacobian",
          [](const Feature& f, const DoubleArray& x) {
            return Eigen::MatrixXd(f.jacobian(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")));
          },
          py::arg("x"), "ds/dx as a dense (dim s, coords*K) array (a copy)")
      .def("measure", &Feature::measure, py::arg("percept"))
      .def(
          "target",
          [](Feature& f, const DoubleArray& x) {
            return Eigen::VectorXd(f.target(to_columns<Eigen::Matrix3Xd>(x, -1, "points (K, 3)")));
          },
          py::arg("points"), "s* of target points (K, 3); a feature with a reference (moments: R*) sets it")
      .def(
          "track",
          [](Feature& f, const DoubleArray& x) { f.track(to_columns<Eigen::Matrix3Xd>(x, -1, "points (K, 3)")); },
          py::arg("points"), "follows the measured points once per period (moments: the order and signs of the axes)")
      .def(
          "condition",
          [](const Feature& f, const DoubleArray& x) {
            return f.condition(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
          },
          py::arg("x"), "how well s is determined at x, in [0, 1] (logged each period as feature_condition)");
  py::class_<PointFeature, Feature, py::smart_holder>(m, "PointFeature", R"doc(Feature points (3.2): s = stacked
positions of Q nodes (dim per point), ds/dx = I. PointFeature(dim, nodes).)doc")
      .def(py::init<int, std::vector<int>>(), py::arg("dim"), py::arg("nodes"));
  py::class_<ContourFourierFeature, Feature, py::smart_holder>(m, "ContourFourierFeature", R"doc(2D contour Fourier
descriptors (5.13): s = (x_g, y_g, a_0, a_1, b_1, ..., a_p, b_p), dim 2 p + 3, of the contour nodes
given in order along it. ContourFourierFeature(nodes, harmonics).)doc")
      .def(py::init<std::vector<int>, int>(), py::arg("nodes"), py::arg("harmonics"))
      .def_property_readonly("harmonics", &ContourFourierFeature::harmonics)
      .def(
          "reconstruct",
          [](const ContourFourierFeature& f, const Eigen::VectorXd& s, const Eigen::VectorXd& theta) {
            return from_columns(f.reconstruct(s, theta));
          },
          py::arg("s"), py::arg("theta"), "the contour rho(theta) of s at the angles theta: (n, 3) points");
  m.def(
      "contour_fourier_thesis_jacobian",
      [](const ContourFourierFeature& f, const DoubleArray& x) {
        return contour_fourier_thesis_jacobian(f, to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
      },
      py::arg("feature"), py::arg("x"), "the thesis's closed form C_c^+ D of (5.14): (2 p + 3, 2 K)");
  py::class_<SphericalFourierFeature, Feature, py::smart_holder>(m, "SphericalFourierFeature", R"doc(3D spherical
Fourier descriptors (5.4): s = (x_g, y_g, z_g, a_00, ..., d_pq), dim 4 (p + 1)(q + 1) - 2 (p + q), of
the surface nodes. SphericalFourierFeature(nodes, p, q).)doc")
      .def(py::init<std::vector<int>, int, int>(), py::arg("nodes"), py::arg("p"), py::arg("q"));
  m.def(
      "spherical_fourier_thesis_jacobian",
      [](const SphericalFourierFeature& f, const DoubleArray& x) {
        return spherical_fourier_thesis_jacobian(f, to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
      },
      py::arg("feature"), py::arg("x"), "the thesis's closed form C_o^+ D of (5.9): (dim s, 3 K)");
  py::class_<MomentsFeature, Feature, py::smart_holder>(m, "MomentsFeature", R"doc(3D moments (5.25): s = (x_g, y_g,
z_g, r1, r2, l1, l2, l3, theta-u of R R*^T), dim 11, of the surface nodes. target(points) sets R*;
track(points) keeps the axes' order and signs between periods. MomentsFeature(nodes).)doc")
      .def(py::init<std::vector<int>>(), py::arg("nodes"))
      .def(
          "eigen_gap",
          [](const MomentsFeature& f, const DoubleArray& x) {
            return f.ellipsoid(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")).eigen_gap;
          },
          py::arg("x"), "the smallest relative gap between the inertia matrix's eigenvalues")
      .def(
          "axes",
          [](const MomentsFeature& f, const DoubleArray& x) {
            const MomentsFeature::Ellipsoid e = f.ellipsoid(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
            return py::make_tuple(Eigen::Vector3d(e.centroid), Eigen::Matrix3d(e.axes), Eigen::Vector3d(e.lengths));
          },
          py::arg("x"), "the ellipsoid: (centroid, axes as columns, lengths)");
  m.def("contour_nodes", &contour_nodes, py::arg("mesh"), py::arg("count") = 0, py::arg("exclude") = std::vector<int>{},
        "a planar mesh's contour nodes in order (counter-clockwise), count spread by arc length (0: all)");
  m.def("surface_nodes", &surface_nodes, py::arg("mesh"), py::arg("count") = 0, py::arg("exclude") = std::vector<int>{},
        py::arg("polar_margin") = 0.0,
        "a 3D mesh's surface nodes (2D: the contour in order), count by farthest-point sampling (0: all), none\n"
        "within polar_margin (rad) of the polar axis through their centroid");
  m.def(
      "hausdorff_distance",
      [](const DoubleArray& a, const DoubleArray& b) {
        return hausdorff_distance(to_columns<Eigen::Matrix3Xd>(a, -1, "a (K, 3)"),
                                  to_columns<Eigen::Matrix3Xd>(b, -1, "b (L, 3)"));
      },
      py::arg("a"), py::arg("b"), "symmetric Hausdorff distance between two point sets (K, 3) and (L, 3), m");
}

}  // namespace msm::py_bind
