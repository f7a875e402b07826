#pragma once
// Thread safety of the objects a running simulation uses (docs/robustness.md, "Threads, Ctrl-C
// and pickling"). simulate and the scenario loop run on a copy of the controller, taken when the
// run starts and written back when it ends, so nothing another thread does to the controller can
// change the run. While it runs, the controller is also marked in use: step(), reset() and
// __setstate__ from any other caller raise RuntimeError rather than act on state that the
// write-back would silently replace. The built-in trajectories are immutable (no setters, and a
// second __init__ is refused by refuse_reinit in convert.hpp), so the runs read them in place.
#include <pybind11/pybind11.h>

#include <atomic>
#include <mutex>
#include <string>
#include <unordered_map>

namespace auvtrack::bindings {

namespace detail_in_use {
inline std::mutex& mutex() {
  static std::mutex m;
  return m;
}
inline std::unordered_map<const void*, int>& table() {
  static std::unordered_map<const void*, int> t;
  return t;
}
inline std::atomic<int>& count() {
  static std::atomic<int> n{0};
  return n;
}
}  // namespace detail_in_use

/// Marks an object as used by a running simulation for the guard's lifetime (nesting allowed).
class InUse {
 public:
  explicit InUse(const void* object) : object_(object) {
    const std::lock_guard<std::mutex> lock(detail_in_use::mutex());
    ++detail_in_use::table()[object_];
    ++detail_in_use::count();
  }
  ~InUse() {
    const std::lock_guard<std::mutex> lock(detail_in_use::mutex());
    auto it = detail_in_use::table().find(object_);
    if (--it->second == 0) detail_in_use::table().erase(it);
    --detail_in_use::count();
  }
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

 private:
  const void* object_;
};

/// Raises RuntimeError when `object` is used by a running simulation (what: its kind and the
/// method called, for the message). One atomic load when no simulation runs.
inline void require_not_in_use(const void* object, const char* what) {
  if (detail_in_use::count().load(std::memory_order_acquire) == 0) return;
  const std::lock_guard<std::mutex> lock(detail_in_use::mutex());
  if (detail_in_use::table().count(object) != 0)
    throw std::runtime_error(
        std::string(what) +
        ": this controller is in use by a running simulation (simulate or a scenario run, on "
        "another thread or in a callback of the run); it cannot be changed until the run ends. "
        "Use a copy (copy.deepcopy) to step it meanwhile");
}

}  // namespace auvtrack::bindings
