// Python bindings of interrupt.hpp: auvtrack._core.CancelToken, the thread-safe flag that stops
// the runs given it (cancel= of _simulate, _simulate_batch and scenario._run_scenario), and
// auvtrack._core.RunCancelled, the RuntimeError those runs raise when it stopped them.
#include <pybind11/pybind11.h>

#include <memory>

#include "interrupt.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

void bind_interrupt(py::module_& m) {
  py::class_<CancelToken, std::shared_ptr<CancelToken>>(
      m, "CancelToken",
      "A thread-safe cancellation flag. Pass it as cancel= to a run; cancel() (from any thread)\n"
      "stops the run at its next poll (every 64 integration steps) and the run raises\n"
      "RunCancelled. A token stays cancelled: use a new one for the next run.")
      .def(py::init<>())
      .def("cancel", &CancelToken::cancel,
           "Asks every run given this token to stop (thread-safe, idempotent).")
      .def_property_readonly("cancelled", &CancelToken::cancelled,
                             "Whether cancel() has been called.")
      .def("__repr__", [](const CancelToken& t) {
        return std::string("CancelToken(cancelled=") + (t.cancelled() ? "True" : "False") + ")";
      });
  py::register_exception<RunCancelledError>(m, "RunCancelled", PyExc_RuntimeError);
  m.attr("RunCancelled").attr("__doc__") =
      "Raised by a run stopped because its CancelToken was cancelled (a RuntimeError).";
}

}  // namespace auvtrack::bindings
