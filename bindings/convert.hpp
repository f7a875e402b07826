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
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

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
  explicit Real(py::object o) : obj(std::move(o)) {}
  py::object obj;
};

/// An integer argument, kept as the caller's object until integer_arg() checks it.
struct Integer {
  Integer() = default;
  Integer(std::int64_t x) : obj(py::int_(x)) {}  // NOLINT(google-explicit-constructor): defaults
  explicit Integer(py::object o) : obj(std::move(o)) {}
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

template <>
struct type_caster<auvtrack::bindings::Integer> {
  PYBIND11_TYPE_CASTER(auvtrack::bindings::Integer, const_name("typing.SupportsIndex"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const auvtrack::bindings::Integer& r, return_value_policy, handle) {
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

/// Raises what a failed numpy conversion of argument `name` left pending: numpy's own
/// ValueError, TypeError, OverflowError or RecursionError (a ragged list, an object numpy cannot
/// read, a self-referencing sequence; numpy < 1.24's VisibleDeprecationWarning for a ragged list
/// under warnings-as-errors too) as a ValueError naming the argument (the original chained as its
/// cause); anything else (a warning turned into an error, KeyboardInterrupt, MemoryError)
/// unchanged. Never returns: a failed conversion's null result is never used.
/// True when the pending exception is numpy's VisibleDeprecationWarning turned into an error:
/// numpy < 1.24 warns (instead of raising ValueError) on a ragged nested sequence. The pending
/// exception is kept pending.
inline bool pending_is_numpy_ragged_warning() {
  if (!PyErr_ExceptionMatches(PyExc_Warning)) return false;
  PyObject *type = nullptr, *value = nullptr, *traceback = nullptr;
  PyErr_Fetch(&type, &value, &traceback);  // nothing may run with an exception pending
  bool matches = false;
  try {
    const py::module_ np = py::module_::import("numpy");
    const py::object where =
        py::hasattr(np, "exceptions") ? np.attr("exceptions") : static_cast<py::object>(np);
    if (py::hasattr(where, "VisibleDeprecationWarning"))
      matches = PyErr_GivenExceptionMatches(type, where.attr("VisibleDeprecationWarning").ptr());
  } catch (const py::error_already_set&) {
    matches = false;  // (the lookup's own error is dropped: the original is restored below)
  }
  PyErr_Restore(type, value, traceback);
  return matches;
}

[[noreturn]] inline void conversion_failed(const char* name, const std::string& expected) {
  if (PyErr_ExceptionMatches(PyExc_ValueError) || PyErr_ExceptionMatches(PyExc_TypeError) ||
      PyErr_ExceptionMatches(PyExc_OverflowError) || PyErr_ExceptionMatches(PyExc_RecursionError) ||
      pending_is_numpy_ragged_warning()) {
    py::raise_from(PyExc_ValueError, (std::string(name) +
                                      " must be an array of real numbers "
                                      "with shape " +
                                      expected + ", but numpy cannot convert it to one")
                                         .c_str());
  }
  throw py::error_already_set();
}

/// The numpy array of an array-like argument: the object itself when it is an ndarray (no copy,
/// its data untouched), otherwise numpy's conversion of it (PyArray_FromAny, errors propagated
/// through conversion_failed). Objects that are not arrays of numbers even as scalars (None,
/// bool, str, bytes, bytearray, complex) are refused before numpy sees them.
inline py::array as_numpy(const py::object& obj, const char* name, const std::string& expected) {
  if (obj.is_none())
    fail(std::string(name) + " must be an array of shape " + expected + ", got None");
  PyObject* o = obj.ptr();
  if (PyBool_Check(o) || PyUnicode_Check(o) || PyBytes_Check(o) || PyByteArray_Check(o) ||
      PyComplex_Check(o))
    fail(std::string(name) + " must be an array of real numbers with shape " + expected + ", got " +
         type_name(obj) + " " + std::string(py::repr(obj)).substr(0, 40));
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  PyObject* raw = py::detail::npy_api::get().PyArray_FromAny_(
      o, nullptr, 0, 0, py::detail::npy_api::NPY_ARRAY_ENSUREARRAY_, nullptr);
  if (raw == nullptr) conversion_failed(name, expected);
  return py::reinterpret_steal<py::array>(raw);
}

/// Raises ValueError unless `a` holds real numbers (an integer or floating dtype): bool,
/// complex, str, bytes, object, datetime and structured dtypes are refused.
inline void require_real_dtype(const py::array& a, const char* name) {
  const char kind = a.dtype().kind();
  if (kind == 'f' || kind == 'i' || kind == 'u') return;
  std::string what = py::str(a.dtype());
  if (kind == 'b')
    what = "bool";
  else if (kind == 'c')
    what += " (complex)";
  fail(std::string(name) + " must hold real numbers (an integer or floating dtype), got dtype " +
       what);
}

/// The float64, C-contiguous copy (or the array itself when it already is one) of an array
/// whose dtype and shape were checked. A cast that numpy reports (a longdouble beyond the
/// float64 range warns; with warnings as errors that is an exception) propagates.
inline Array to_float64(const py::array& a, const char* name, const std::string& expected) {
  PyObject* raw = py::detail::npy_api::get().PyArray_FromAny_(
      a.ptr(), py::dtype::of<double>().release().ptr(), 0, 0,
      py::detail::npy_api::NPY_ARRAY_ENSUREARRAY_ | py::array::c_style | py::array::forcecast,
      nullptr);
  if (raw == nullptr) conversion_failed(name, expected);
  return py::reinterpret_steal<Array>(raw);
}

/// The validated conversion path of every array argument: as_numpy (no copy of an ndarray),
/// the dtype checked, then the shape (`accept(array)`, before any copy, so that a huge broadcast
/// view is refused from its shape alone; `expected` describes the allowed shapes), then the
/// conversion to float64. Finiteness is checked by the callers.
template <class Accept>
Array checked_array(const py::object& obj, const char* name, const std::string& expected,
                    Accept accept) {
  const py::array raw = as_numpy(obj, name, expected);
  require_real_dtype(raw, name);
  if (!accept(raw))
    fail(std::string(name) + " must have shape " + expected + ", got " + shape_string(raw));
  return to_float64(raw, name, expected);
}

/// checked_array for a fixed shape.
inline Array fixed_shape_array(const py::object& obj, const char* name,
                               std::initializer_list<py::ssize_t> shape) {
  std::string expected = "(";
  std::size_t k = 0;
  for (const py::ssize_t n : shape) {
    expected += std::to_string(n);
    expected += (shape.size() == 1) ? "," : (++k < shape.size() ? ", " : "");
  }
  expected += ")";
  return checked_array(obj, name, expected, [&](const py::array& a) {
    if (a.ndim() != static_cast<py::ssize_t>(shape.size())) return false;
    py::ssize_t i = 0;
    for (const py::ssize_t n : shape)
      if (a.shape(i++) != n) return false;
    return true;
  });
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
/// array. Booleans, complex numbers, strings, bytes and None raise ValueError. Not yet checked
/// for finiteness (see real_arg).
inline double real(const Real& r, const char* name) {
  const py::object& obj = r.obj;
  PyObject* o = obj.ptr();
  if (obj.is_none() || PyBool_Check(o) || PyUnicode_Check(o) || PyBytes_Check(o) ||
      PyByteArray_Check(o) || PyComplex_Check(o))
    fail(std::string(name) + " must be a real number, got " + type_name(obj) +
         (obj.is_none() ? std::string() : " " + std::string(py::repr(obj)).substr(0, 40)));
  if (PyFloat_Check(o)) return PyFloat_AS_DOUBLE(o);
  if (PyLong_Check(o)) {
    const double x = PyLong_AsDouble(o);
    if (x == -1.0 && PyErr_Occurred()) {  // OverflowError: beyond the double range
      PyErr_Clear();
      fail(std::string(name) + " must be a finite number, got an int beyond the float64 range");
    }
    return x;
  }
  const py::array a = as_numpy(obj, name, "()");
  if (a.ndim() != 0)
    fail(std::string(name) + " must be a real number (a scalar), got " + type_name(obj) +
         " of shape " + shape_string(a));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    fail(std::string(name) + " must be a real number, got " + type_name(obj) + " of dtype " +
         std::string(py::str(a.dtype())));
  return to_float64(a, name, "()").data()[0];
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
  const Array a = fixed_shape_array(x.obj, name, {N});
  require_finite(a, name);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
}

/// A finite matrix of shape (R, C).
template <int R, int C>
Eigen::Matrix<double, R, C> matrix_arg(const ArrayLike& x, const char* name) {
  const Array a = fixed_shape_array(x.obj, name, {R, C});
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

/// What broadcast_arg accepts besides finite values.
enum class NonFinite { none, plus_inf, both_inf };

/// A length-N vector given as a real number (broadcast) or an array of shape (N,). Entries must
/// be finite, or also +inf (NonFinite::plus_inf, e.g. a projection bound) or +-inf
/// (NonFinite::both_inf, e.g. thrust limits); NaN is always rejected.
template <int N>
Eigen::Matrix<double, N, 1> broadcast_arg(const ArrayLike& x, const char* name,
                                          NonFinite allowed = NonFinite::none) {
  const std::string expected = "(" + std::to_string(N) + ",)";
  const Array a = checked_array(
      x.obj, name, expected + " (or be a single number, used for every term)",
      [](const py::array& r) { return r.ndim() == 0 || (r.ndim() == 1 && r.shape(0) == N); });
  Eigen::Matrix<double, N, 1> v;
  if (a.ndim() == 0)
    v.setConstant(*a.data());
  else
    v = Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
  const char* rule = allowed == NonFinite::none       ? "finite"
                     : allowed == NonFinite::plus_inf ? "finite or +inf"
                                                      : "finite or +-inf (no NaN)";
  for (int i = 0; i < N; ++i) {
    const bool ok = std::isfinite(v[i]) ||
                    (allowed == NonFinite::plus_inf && v[i] > 0.0 && std::isinf(v[i])) ||
                    (allowed == NonFinite::both_inf && std::isinf(v[i]));
    if (!ok)
      fail(std::string(name) + " must be " + rule + ", but entry " + std::to_string(i) + " is " +
           number_string(v[i]));
  }
  return v;
}

/// broadcast_arg with +inf allowed or not (the gains' theta_max allows it).
template <int N>
Eigen::Matrix<double, N, 1> broadcast_arg(const ArrayLike& x, const char* name, bool allow_inf) {
  return broadcast_arg<N>(x, name, allow_inf ? NonFinite::plus_inf : NonFinite::none);
}

/// A finite real scalar > 0 (or >= 0 when allow_zero) given as a plain double (computed, not a
/// Python argument).
inline double positive_value(double x, const char* name, bool allow_zero = false) {
  return positive_arg(x, name, allow_zero);
}

/// An integer in [lo, hi]: a Python int or a numpy integer (anything with __index__ but bool);
/// floats (even 2.0), bool, str and None raise ValueError naming the argument.
inline std::int64_t integer_arg(const Integer& x, const char* name, std::int64_t lo,
                                std::int64_t hi = std::numeric_limits<std::int64_t>::max()) {
  PyObject* o = x.obj.ptr();
  const auto range = [&]() {
    return std::string(name) + " must be an integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
  };
  // numpy's bool scalar is refused before __index__, which numpy (1.x to 2.2 at least) answers
  // with a DeprecationWarning (an error under warnings-as-errors) rather than a TypeError.
  if (o == nullptr || x.obj.is_none() || PyBool_Check(o) || PyFloat_Check(o) ||
      PyUnicode_Check(o) || PyBytes_Check(o) || PyComplex_Check(o) ||
      py::isinstance(x.obj, py::module_::import("numpy").attr("bool_")) ||
      (py::isinstance<py::array>(x.obj) &&
       py::reinterpret_borrow<py::array>(x.obj).dtype().kind() == 'b'))
    fail(range() + ", got " + type_name(x.obj) + " " + std::string(py::repr(x.obj)).substr(0, 40));
  PyObject* index = PyNumber_Index(o);
  if (index == nullptr) {
    if (!PyErr_ExceptionMatches(PyExc_TypeError)) throw py::error_already_set();
    PyErr_Clear();
    fail(range() + ", got " + type_name(x.obj));
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (v == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow != 0 || v < lo || v > hi)
    fail(range() + ", got " +
         (overflow != 0 ? std::string(py::str(x.obj)).substr(0, 40) : std::to_string(v)));
  return static_cast<std::int64_t>(v);
}

/// An unsigned 64-bit integer (a seed): an int in [0, 2**64 - 1], with integer_arg's rules.
inline std::uint64_t seed_arg(const Integer& x, const char* name) {
  PyObject* o = x.obj.ptr();
  if (o != nullptr && PyLong_Check(o) && !PyBool_Check(o)) {
    const unsigned long long v = PyLong_AsUnsignedLongLong(o);
    if (!(v == static_cast<unsigned long long>(-1) && PyErr_Occurred())) return v;
    PyErr_Clear();
    fail(std::string(name) + " must be an integer in [0, 2**64 - 1], got " +
         std::string(py::str(x.obj)).substr(0, 40));
  }
  return static_cast<std::uint64_t>(integer_arg(x, name, 0));
}

/// Raises ValueError unless a pickled state (the tuple __setstate__ receives) has n items: a
/// state from another version, or not one of ours, is refused rather than misread.
inline void state_size(const py::tuple& state, std::size_t n, const char* cls) {
  if (state.size() != n)
    fail(std::string("cannot unpickle ") + cls + ": its state must be a tuple of " +
         std::to_string(n) + " items, got " + std::to_string(state.size()));
}

/// Pickle support (py::pickle) that also keeps the instance __dict__ of a Python subclass (e.g.
/// auvtrack.Vehicle's name and thrusters): the state is (get(object), __dict__ or None), and
/// unpickling rebuilds the C++ object with set(state) (which checks it like the constructor)
/// and restores the dict. `cls` names the class in the errors.
template <class T, class Get, class Set>
auto pickle_with_dict(const char* cls, Get get, Set set) {
  return py::pickle(
      [get](const py::object& self) -> py::tuple {
        py::object d = py::none();
        if (py::hasattr(self, "__dict__")) d = self.attr("__dict__");
        return py::make_tuple(get(self.cast<const T&>()), d);
      },
      [set,
       cls](const py::tuple& s) -> std::pair<decltype(set(std::declval<py::tuple>())), py::dict> {
        state_size(s, 2, cls);
        if (!py::isinstance<py::tuple>(s[0]) || !(s[1].is_none() || py::isinstance<py::dict>(s[1])))
          fail(std::string("cannot unpickle ") + cls + ": its state is not (tuple, dict or None)");
        py::dict d;
        if (!s[1].is_none()) d = s[1].cast<py::dict>();
        return std::make_pair(set(s[0].cast<py::tuple>()), d);
      });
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
