// Bindings of the perception stage: percepts, the Perception base (subclassable from Python), the marker perception.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
#include "msm/perception/perception.hpp"
#include "numpy_eigen.hpp"
#include "trampoline.hpp"

namespace msm::py_bind {

namespace {

/// update(measurement, twin) -> Percept, an (Q, 3) array of points, or None (no data).
class PyPerception : public Perception, public py::trampoline_self_life_support {
 public:
  MSM_PY_NAME_AND_RESET(Perception)
  PerceptionStatus update(const Measurement& m, ModelTwin& twin) override {
    py::gil_scoped_acquire gil;
    const py::object r =
        call_override<Perception>(this, "Perception", "update", m, py::cast(&twin, py::return_value_policy::reference));
    percept_ = Percept{};
    percept_.stamp = m.stamp;
    if (r.is_none()) return PerceptionStatus::kNoData;
    if (py::isinstance<Percept>(r))
      percept_ = r.cast<Percept>();
    else
      percept_ = Percept{m.stamp, true, points_result(r, -1, "Perception", "update")};
    if (!percept_.valid) return PerceptionStatus::kNoData;
    if (!percept_.points.allFinite()) {
      percept_.valid = false;
      return PerceptionStatus::kNonFinite;
    }
    return PerceptionStatus::kOk;
  }
  const Percept& percept() const override { return percept_; }

 private:
  Percept percept_;
};

}  // namespace

void bind_perception(py::module_& m) {
  py::class_<Percept>(m, "Percept", "What the features read: stamp (s), valid, points (Q, 3) m.")
      .def(py::init([](const DoubleArray& points, double stamp, bool valid) {
             return Percept{stamp, valid, to_columns<Eigen::Matrix3Xd>(points, -1, "points")};
           }),
           py::arg("points"), py::arg("stamp") = 0.0, py::arg("valid") = true)
      .def_readwrite("stamp", &Percept::stamp)
      .def_readwrite("valid", &Percept::valid)
      .def_property(
          "points", [](const Percept& p) { return from_columns(p.points); },
          [](Percept& p, const DoubleArray& a) { p.points = to_columns<Eigen::Matrix3Xd>(a, -1, "points"); })
      .def_readwrite("twin_error", &Percept::twin_error,
                     "largest observed point to twin node distance, m (NaN: unknown)");
  py::class_<Perception, PyPerception, py::smart_holder>(m, "Perception", R"doc(Base class of perception.

update(measurement, twin) turns a Measurement into the percept (returns a Percept, an
(Q, 3) array of feature points, or None for no data) and may correct the twin
(twin.set_constraint_forces). percept() is the last result.)doc")
      .def(py::init<>())
      .def("name", &Perception::name)
      .def(
          "update",
          [](Perception& p, const Measurement& meas, ModelTwin& twin) {
            return std::string(status_name(p.update(meas, twin)));
          },
          py::arg("measurement"), py::arg("twin"), "returns the status: ok | no data | non-finite measurement")
      .def("percept", &Perception::percept);
  def_keys(py::class_<MarkerCorrection>(m, "MarkerCorrection", R"doc(The twin corrections of the marker perception:
gain K (N/m; 0: none) and max_force (N per node; 0: no limit) of the constraint forces (4.7),
stable below 2 D_v / T; projection (fraction of the gap in [0, 1]; 0: none) and max_shift (m per
measurement; 0: no limit) of the state moved onto the markers, the free nodes following
quasi-statically.)doc"))
      .def(kwargs_init<MarkerCorrection>());
  py::class_<MarkerPerception, Perception, py::smart_holder>(m, "MarkerPerception", R"doc(Marker q is feature point q,
seen at twin node nodes[q]; with a correction gain the constraint forces (4.7) pull the
twin's marker nodes to the measured markers. percept().twin_error: the drift, m.)doc")
      .def(py::init<int, std::vector<int>, MarkerCorrection>(), py::arg("num_points"),
           py::arg("nodes") = std::vector<int>{}, py::arg_v("correction", MarkerCorrection{}, "MarkerCorrection()"));
}

}  // namespace msm::py_bind
