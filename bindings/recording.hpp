#pragma once
// The recorder shared by the closed-loop bindings (bind_simulate.cpp, bind_batch.cpp): float64
// numpy arrays allocated before the run, for the quantities asked for (fields=), and one
// SampleArrays (auvtrack/sample_arrays.hpp) per run that writes each Sample of
// auvtrack::simulate into them. One writer serves one run, so the runs of a batch can be
// recorded from several threads at once (each thread writes only its own rows and never touches
// a Python object).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "auvtrack/sample_arrays.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

namespace py = pybind11;

using SampleWriter = SampleArrays<double>;

/// A set of the quantities of kSampleFields: bit k for kSampleFields[k] (bit 0, t, always set).
using FieldSet = unsigned;
inline constexpr FieldSet kAllFields = (1u << kSampleFieldCount) - 1u;

/// A fields= argument: None for every name of `names` (count of them), or a list of names from
/// it (bit k for names[k]; bit 0, t, is always set). Unknown names and non-strings raise
/// ValueError naming the allowed ones.
inline unsigned field_set_arg(const py::object& fields, const char* const* names, int count) {
  const unsigned all = (1u << count) - 1u;
  if (fields.is_none()) return all;
  if (py::isinstance<py::str>(fields) || !py::isinstance<py::sequence>(fields))
    fail("fields must be None or a list of names, got " + type_name(fields));
  unsigned set = 1u;
  for (const py::handle item : fields) {
    if (!py::isinstance<py::str>(item))
      fail("fields must hold names (str), got " + type_name(item));
    const std::string name = item.cast<std::string>();
    bool known = false;
    for (int k = 0; k < count; ++k) {
      if (name == names[k]) {
        set |= 1u << k;
        known = true;
      }
    }
    if (!known) {
      std::string allowed;
      for (int k = 0; k < count; ++k) allowed += (k ? ", " : "") + std::string(names[k]);
      fail("fields: unknown name '" + name.substr(0, 40) + "' (allowed: " + allowed + ")");
    }
  }
  return set;
}

/// The fields= argument of simulate and simulate_batch: the quantities of kSampleFields.
inline FieldSet fields_arg(const py::object& fields) {
  static const std::array<const char*, kSampleFieldCount> names = [] {
    std::array<const char*, kSampleFieldCount> n{};
    for (int k = 0; k < kSampleFieldCount; ++k) n[k] = kSampleFields<double>[k].name;
    return n;
  }();
  return field_set_arg(fields, names.data(), kSampleFieldCount);
}

/// The output arrays of `runs` runs of `samples` samples each, for the quantities in `fields`:
/// shapes (samples, ...) for a single run (runs == 0) or (runs, samples, ...) for a batch.
/// Allocated uninitialised, with the GIL held, as views of one block: one large allocation,
/// which numpy backs with huge pages where the system offers them, costs a handful of page
/// faults where nine separate arrays cost one per 4 KiB page (about 1 900 for the 25 s helix, a
/// third of the run's time).
class Recording {
 public:
  Recording(std::int64_t runs, std::int64_t samples, FieldSet fields = kAllFields)
      : fields_(fields | 1u), samples_(samples), rows_((runs > 0 ? runs : 1) * samples) {
    std::int64_t width = 0;
    for (int k = 0; k < kSampleFieldCount; ++k)
      if (recorded(k)) width += kSampleFields<double>[k].width;
    block_ = py::array_t<double>(static_cast<py::ssize_t>(width * rows_));
    double* next = block_.mutable_data();
    for (int k = 0; k < kSampleFieldCount; ++k) {
      if (!recorded(k)) continue;
      const int w = kSampleFields<double>[k].width;
      arrays_[k] = py::array_t<double>(shape(runs, samples, w), next, block_);
      next += w * rows_;
    }
  }

  /// The writer of run `run` (0 for a single run); safe to use without the GIL. Its pointers
  /// for the quantities not recorded are null.
  [[nodiscard]] SampleWriter writer(std::int64_t run = 0) {
    const std::int64_t row = run * samples_;
    SampleWriter w;
    for (int k = 0; k < kSampleFieldCount; ++k) {
      if (!recorded(k)) continue;
      const SampleField<double>& f = kSampleFields<double>[k];
      w.*(f.array) = arrays_[k].mutable_data() + f.width * row;
    }
    return w;
  }

  /// The recorded arrays as a dict with the names of SimulationResult's fields.
  [[nodiscard]] py::dict arrays() const {
    py::dict d;
    for (int k = 0; k < kSampleFieldCount; ++k)
      if (recorded(k)) d[kSampleFields<double>[k].name] = arrays_[k];
    return d;
  }

 private:
  [[nodiscard]] bool recorded(int k) const noexcept { return ((fields_ >> k) & 1u) != 0; }

  /// (runs, samples) or (samples), then (3), (3, 3) or (6) by the quantity's width.
  static std::vector<py::ssize_t> shape(std::int64_t runs, std::int64_t samples, int width) {
    std::vector<py::ssize_t> s;
    if (runs > 0) s.push_back(static_cast<py::ssize_t>(runs));
    s.push_back(static_cast<py::ssize_t>(samples));
    if (width == 9) {
      s.push_back(3);
      s.push_back(3);
    } else if (width > 1) {
      s.push_back(width);
    }
    return s;
  }

  FieldSet fields_;
  std::int64_t samples_, rows_;
  py::array_t<double> block_;  // the memory of all the recorded arrays
  std::array<py::array_t<double>, kSampleFieldCount> arrays_;
};

}  // namespace auvtrack::bindings
