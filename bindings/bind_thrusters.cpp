// Python bindings of auvtrack/thrusters.hpp (submodule auvtrack._core.thrusters): fixed thruster
// counts 6 and 8 (Thrusters6, Thrusters8); auvtrack.thrusters.Thrusters picks the class.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include "auvtrack/thrusters.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

Saturation saturation_arg(const std::string& name) {
  if (name == "scale") return Saturation::scale;
  if (name == "clip") return Saturation::clip;
  if (name == "none") return Saturation::none;
  fail(
      "saturation must be 'scale' (keeps the wrench direction), 'clip' (per thruster) or 'none', "
      "got '" +
      name + "'");
}

std::string saturation_name(Saturation s) {
  switch (s) {
    case Saturation::scale:
      return "scale";
    case Saturation::clip:
      return "clip";
    case Saturation::none:
      return "none";
  }
  return "unknown";
}

/// A limit vector of length N from a real number or an (N,) array; +-inf allowed, NaN not.
template <int N>
Eigen::Matrix<double, N, 1> limit_arg(const ArrayLike& x, const char* name) {
  return broadcast_arg<N>(x, name, NonFinite::both_inf);
}

/// The saturation argument: one of the names of saturation_arg, as a str (not bytes).
Saturation saturation_of(const py::object& obj) {
  if (!py::isinstance<py::str>(obj))
    fail("saturation must be 'scale', 'clip' or 'none' (a str), got " + type_name(obj));
  return saturation_arg(obj.cast<std::string>());
}

/// The parameters of a thruster set, each checked and named (the constructor and unpickling).
template <int N>
ThrusterParameters<double, N> thruster_parameters(const ArrayLike& allocation,
                                                  const ArrayLike& f_min, const ArrayLike& f_max,
                                                  const py::object& saturation,
                                                  const Real& time_constant) {
  ThrusterParameters<double, N> p;
  p.B = matrix_arg<6, N>(allocation, "allocation");
  p.f_min = limit_arg<N>(f_min, "f_min");
  p.f_max = limit_arg<N>(f_max, "f_max");
  p.saturation = saturation_of(saturation);
  p.time_constant = positive_arg(time_constant, "time_constant", /*allow_zero=*/true);
  check_or_raise(p.check());
  return p;
}

template <int N>
void def_thrusters(py::module_& m, const char* name) {
  using T = Thrusters<double, N>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  const std::string n = std::to_string(N);
  py::class_<T>(
      m, name,
      ("N = " + n +
       " thrusters (thrusters.hpp): u = B f, minimum-norm allocation f = B^+ u with\n"
       "B^+ = B^T (B B^T)^-1 computed once, per-thruster limits enforced by clipping or by one\n"
       "scale factor (which keeps the wrench direction), optional first-order lag T f' = f_s - f.")
          .c_str())
      .def(py::init([](const ArrayLike& allocation, const ArrayLike& f_min, const ArrayLike& f_max,
                       const py::object& saturation, const Real& time_constant) {
             return T(thruster_parameters<N>(allocation, f_min, f_max, saturation, time_constant));
           }),
           "allocation"_a, "f_min"_a = ArrayLike{py::float_(-INFINITY)},
           "f_max"_a = ArrayLike{py::float_(INFINITY)}, "saturation"_a = py::str("scale"),
           "time_constant"_a = 0.0,
           ("Parameters\n----------\nallocation : array_like (6, " + n +
            ")\n    B: column i is (d_i, r_i x d_i), the wrench of a unit force of thruster i; "
            "rank 6.\n"
            "f_min, f_max : float or (" +
            n +
            ",)\n    Thrust limits, N, f_min <= 0 <= f_max (+-inf: no limit).\n"
            "saturation : {'scale', 'clip', 'none'}\ntime_constant : float\n    s, >= 0 (0: no "
            "thruster dynamics).\n\n"
            "Raises\n------\nValueError\n    For a wrong shape, NaN, rank < 6, or inconsistent "
            "limits.")
               .c_str())
      .def_property_readonly(
          "count", [](const T&) { return N; }, "Number of thrusters N.")
      .def_property_readonly(
          "allocation", [](const T& t) { return t.allocation(); }, "B (6, N).")
      .def_property_readonly(
          "pseudo_inverse", [](const T& t) { return t.pseudo_inverse(); }, "B^+ (N, 6).")
      .def_property_readonly(
          "f_min", [](const T& t) { return t.parameters().f_min; }, "Lower limits, N.")
      .def_property_readonly(
          "f_max", [](const T& t) { return t.parameters().f_max; }, "Upper limits, N.")
      .def_property_readonly("saturation",
                             [](const T& t) { return saturation_name(t.parameters().saturation); })
      .def_property_readonly(
          "time_constant", [](const T& t) { return t.parameters().time_constant; }, "s.")
      .def_property_readonly(
          "pass_through", [](const T& t) { return t.pass_through(); },
          "Whether every finite command is applied as it is: B = I, no lag and no limit a finite\n"
          "force reaches (the thrusters of a scenario without a [thrusters] section).")
      .def(
          "allocate",
          [](const T& t, const ArrayLike& u) { return t.allocate(vector_arg<6>(u, "u")); }, "u"_a,
          "The minimum-norm forces f = B^+ u (N,) with B f = u.")
      .def(
          "wrench", [](const T& t, const ArrayLike& f) { return t.wrench(vector_arg<N>(f, "f")); },
          "f"_a, "The body-frame wrench B f (6,).")
      .def(
          "saturate",
          [](const T& t, const ArrayLike& f) {
            bool limited = false;
            const VectorN out = t.saturate(vector_arg<N>(f, "f"), &limited);
            return py::make_tuple(out, limited);
          },
          "f"_a, "(f_s, limited): the forces within the limits, and whether any limit acted.")
      .def(pickle_with_dict<T>(
          "Thrusters",
          [](const T& t) {
            return py::make_tuple(t.allocation(), t.parameters().f_min, t.parameters().f_max,
                                  saturation_name(t.parameters().saturation),
                                  t.parameters().time_constant);
          },
          [](const py::tuple& s) {
            state_size(s, 5, "Thrusters");
            return T(thruster_parameters<N>(ArrayLike{s[0]}, ArrayLike{s[1]}, ArrayLike{s[2]}, s[3],
                                            Real{s[4]}));
          }));
}

}  // namespace

void bind_thrusters(py::module_& m) {
  py::module_ tm =
      m.def_submodule("thrusters", "Thruster allocation, saturation and dynamics (thrusters.hpp).");
  def_thrusters<6>(tm, "Thrusters6");
  def_thrusters<8>(tm, "Thrusters8");
}

}  // namespace auvtrack::bindings
