#pragma once
// Conversion of Python arguments to fixed-size Eigen types, with the checks every public entry
// point needs: type and dtype, shape, finiteness, and (for rotations) distance from SO(3). Every
// failure raises ValueError naming the argument, what was wrong and what is allowed
// (docs/robustness.md lists every case).
//
// Arguments arrive as `ArrayLike` and `Real`: type casters that accept any Python object, so that
// the checks (and their messages) are ours rather than pybind11's generic "incompatible function
// arguments" TypeError, while the stubs still show the usual numpy / float annotations.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "auvtrack/so3.hpp"

namespace auvtrack::bindings {

namespace py = pybind11;

/// A float64, C-contiguous numpy view of any array-like argument.
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An array-like argument, kept as the caller's object until array_arg() checks and converts it.
struct ArrayLike {
  py::object obj;
};

/// An optional array-like argument (None allowed), checked by the optional_*_arg functions.
struct OptionalArrayLike {
  py::object obj;
};

/// A real-number argument, kept as the caller's object until real() checks and converts it.
struct Real {
  Real() = default;
  Real(double x) : obj(py::float_(x)) {}  // NOLINT(google-explicit-constructor): for defaults
  py::object obj;
};

}  // namespace auvtrack::bindings

namespace pybind11::detail {

template <>
struct type_caster<auvtrack::bindings::ArrayLike> {
  PYBIND11_TYPE_CASTER(auvtrack::bindings::ArrayLike,
                       const_name("typing.Annotated[numpy.typing.ArrayLike, numpy.float64]"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const auvtrack::bindings::ArrayLike& a, return_value_policy, handle) {
    return a.obj.inc_ref();
  }
};

template <>
struct type_caster<auvtrack::bindings::OptionalArrayLike> {
  PYBIND11_TYPE_CASTER(
      auvtrack::bindings::OptionalArrayLike,
      const_name("typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const auvtrack::bindings::OptionalArrayLike& a, return_value_policy, handle) {
    return a.obj.inc_ref();
  }
};

template <>
struct type_caster<auvtrack::bindings::Real> {
  PYBIND11_TYPE_CASTER(auvtrack::bindings::Real,
                       const_name("typing.SupportsFloat | typing.SupportsIndex"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const auvtrack::bindings::Real& r, return_value_policy, handle) {
    return r.obj.inc_ref();
  }
};

}  // namespace pybind11::detail

namespace auvtrack::bindings {

/// Rotation matrices whose |R^T R - I|_F exceeds this are rejected; closer ones are projected.
inline constexpr double kRotationTolerance = 1e-6;

inline std::string shape_string(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    out += std::to_string(a.shape(i));
    if (a.ndim() == 1)
      out += ",";
    else if (i + 1 < a.ndim())
      out += ", ";
  }
  return out + ")";
}

inline std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__"));
}

inline std::string number_string(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

[[noreturn]] inline void fail(const std::string& message) {
  throw py::value_error(message);
}

/// Converts an argument to a float64, C-contiguous array, accepting only real numeric input
/// (Python numbers, sequences of them, or numpy arrays of integer or floating dtype): booleans,
/// complex numbers, strings, None and other objects raise ValueError. Shape and finiteness are
/// checked by the callers. `expected` describes the allowed shape(s) for the messages.
inline Array numeric_array(const py::object& obj, const char* name, const std::string& expected) {
  if (obj.is_none())
    fail(std::string(name) + " must be an array of shape " + expected + ", got None");
  const py::array raw = py::array::ensure(obj);
  if (!raw)
    fail(std::string(name) + " must be an array of real numbers with shape " + expected +
         ", got a " + type_name(obj) + " that numpy cannot convert to one");
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    std::string what = py::str(raw.dtype());
    if (kind == 'b')
      what = "bool";
    else if (kind == 'c')
      what += " (complex)";
    fail(std::string(name) + " must hold real numbers (an integer or floating dtype), got dtype " +
         what);
  }
  return Array::ensure(raw);
}

inline void require_finite(const Array& a, const char* name) {
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(d[i])) {
      std::ostringstream s;
      s << name << " must be finite (no NaN or Inf), but entry " << i << " (flat index) is "
        << d[i];
      fail(s.str());
    }
  }
}

/// A real number: a Python int or float, a numpy integer or floating scalar, or a 0-d numeric
/// array. Booleans, complex numbers, strings and None raise ValueError. Not yet checked for
/// finiteness (see real_arg).
inline double real(const Real& r, const char* name) {
  const py::object& obj = r.obj;
  if (obj.is_none() || py::isinstance<py::bool_>(obj) || py::isinstance<py::str>(obj) ||
      py::isinstance<py::bytes>(obj))
    fail(std::string(name) + " must be a real number, got " + type_name(obj) +
         (obj.is_none() ? std::string() : " " + std::string(py::repr(obj))));
  if (py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::isinstance<py::int_>(obj)) {
    const double x = PyLong_AsDouble(obj.ptr());
    if (x == -1.0 && PyErr_Occurred()) {  // OverflowError: beyond the double range
      PyErr_Clear();
      fail(std::string(name) + " must be a finite number, got an int beyond the float64 range");
    }
    return x;
  }
  const py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 0)
    fail(std::string(name) + " must be a real number (a scalar), got " + type_name(obj));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    fail(std::string(name) + " must be a real number, got " + type_name(obj) + " of dtype " +
         std::string(py::str(a.dtype())));
  return Array::ensure(a).data()[0];
}

/// A finite real scalar.
inline double real_arg(const Real& r, const char* name) {
  const double x = real(r, name);
  if (!std::isfinite(x))
    fail(std::string(name) + " must be a finite number, got " + number_string(x));
  return x;
}

/// A finite real scalar.
inline double scalar_arg(double x, const char* name) {
  if (!std::isfinite(x))
    fail(std::string(name) + " must be a finite number, got " + number_string(x));
  return x;
}

/// A finite scalar > 0 (or >= 0 when allow_zero).
inline double positive_arg(double x, const char* name, bool allow_zero = false) {
  scalar_arg(x, name);
  if (allow_zero ? !(x >= 0.0) : !(x > 0.0)) {
    std::ostringstream s;
    s << name << " must be " << (allow_zero ? ">= 0" : "> 0") << ", got " << number_string(x);
    fail(s.str());
  }
  return x;
}

/// A finite real scalar > 0 (or >= 0 when allow_zero).
inline double positive_arg(const Real& r, const char* name, bool allow_zero = false) {
  return positive_arg(real_arg(r, name), name, allow_zero);
}

/// A finite vector of shape (N,).
template <int N>
Eigen::Matrix<double, N, 1> vector_arg(const ArrayLike& x, const char* name) {
  const std::string expected = "(" + std::to_string(N) + ",)";
  const Array a = numeric_array(x.obj, name, expected);
  if (a.ndim() != 1 || a.shape(0) != N)
    fail(std::string(name) + " must have shape " + expected + ", got " + shape_string(a));
  require_finite(a, name);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
}

/// A finite matrix of shape (R, C).
template <int R, int C>
Eigen::Matrix<double, R, C> matrix_arg(const ArrayLike& x, const char* name) {
  const std::string expected = "(" + std::to_string(R) + ", " + std::to_string(C) + ")";
  const Array a = numeric_array(x.obj, name, expected);
  if (a.ndim() != 2 || a.shape(0) != R || a.shape(1) != C)
    fail(std::string(name) + " must have shape " + expected + ", got " + shape_string(a));
  require_finite(a, name);
  return Eigen::Map<const Eigen::Matrix<double, R, C, Eigen::RowMajor>>(a.data());
}

/// A rotation matrix: finite, shape (3, 3), det > 0 and |R^T R - I|_F <= kRotationTolerance.
/// Accepted matrices are projected onto SO(3), so slightly non-orthogonal input (e.g. from a
/// float sensor) is repaired rather than rejected.
inline Matrix3<double> rotation_arg(const ArrayLike& x, const char* name) {
  const Matrix3<double> m = matrix_arg<3, 3>(x, name);
  const double det = m.determinant();
  const double err = (m.transpose() * m - Matrix3<double>::Identity()).norm();
  if (!(det > 0.0) || !(err <= kRotationTolerance)) {
    std::ostringstream s;
    s << name
      << " must be a rotation matrix (det > 0 and |R^T R - I|_F <= auvtrack.so3.ROTATION_TOLERANCE "
         "= "
      << kRotationTolerance << "; closer matrices are projected onto SO(3)), but ";
    if (!(det > 0.0))
      s << "det(" << name << ") = " << det << " (a reflection or a singular matrix)";
    else
      s << "|R^T R - I|_F = " << err;
    fail(s.str());
  }
  return so3::project<double>(m);
}

/// A rotation matrix, or the identity for None.
inline Matrix3<double> optional_rotation_arg(const OptionalArrayLike& x, const char* name) {
  return x.obj.is_none() ? Matrix3<double>::Identity() : rotation_arg(ArrayLike{x.obj}, name);
}

/// A finite vector of shape (N,), or zero for None.
template <int N>
Eigen::Matrix<double, N, 1> optional_vector_arg(const OptionalArrayLike& x, const char* name) {
  return x.obj.is_none() ? Eigen::Matrix<double, N, 1>::Zero()
                         : vector_arg<N>(ArrayLike{x.obj}, name);
}

/// A length-N gain vector given as a real number (broadcast) or an array of shape (N,). Entries
/// must be finite, or finite or +inf when allow_inf (NaN and -inf are always rejected).
template <int N>
Eigen::Matrix<double, N, 1> broadcast_arg(const ArrayLike& x, const char* name,
                                          bool allow_inf = false) {
  const std::string expected = "(" + std::to_string(N) + ",)";
  const Array a =
      numeric_array(x.obj, name, "() or " + expected + " (a number or one value per term)");
  if (!(a.ndim() == 0 || (a.ndim() == 1 && a.shape(0) == N)))
    fail(std::string(name) + " must have shape " + expected +
         " (or be a single number, used for every term), got " + shape_string(a));
  Eigen::Matrix<double, N, 1> v;
  if (a.ndim() == 0)
    v.setConstant(*a.data());
  else
    v = Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
  for (int i = 0; i < N; ++i) {
    const bool ok =
        std::isfinite(v[i]) || (allow_inf && v[i] == std::numeric_limits<double>::infinity());
    if (!ok)
      fail(std::string(name) + " must be " + (allow_inf ? "finite or +inf" : "finite") +
           ", but entry " + std::to_string(i) + " is " + number_string(v[i]));
  }
  return v;
}

// Overloads for arrays already converted to float64 (Array) and for plain objects: the same
// shape and finiteness checks (the dtype of an Array was fixed by its conversion).

template <int N>
Eigen::Matrix<double, N, 1> vector_arg(const Array& a, const char* name) {
  return vector_arg<N>(ArrayLike{a}, name);
}

template <int R, int C>
Eigen::Matrix<double, R, C> matrix_arg(const Array& a, const char* name) {
  return matrix_arg<R, C>(ArrayLike{a}, name);
}

inline Matrix3<double> rotation_arg(const Array& a, const char* name) {
  return rotation_arg(ArrayLike{a}, name);
}

template <int N>
Eigen::Matrix<double, N, 1> broadcast_arg(const py::object& obj, const char* name,
                                          bool allow_inf = false) {
  return broadcast_arg<N>(ArrayLike{obj}, name, allow_inf);
}

/// Raises ValueError with the message of a C++ check() when it reports a problem.
inline void check_or_raise(const char* error) {
  if (error) fail(error);
}

/// Raises ValueError when a computed result is not finite although every input was: the inputs
/// were too large for the computation (overflow). `what` names the result, `inputs` the inputs.
template <typename Derived>
void require_finite_result(const Eigen::MatrixBase<Derived>& x, const char* what,
                           const char* inputs) {
  if (!x.allFinite())
    fail(std::string(what) + " is not finite: " + inputs +
         " are finite but too large for it (floating-point overflow); scale them down");
}

}  // namespace auvtrack::bindings
