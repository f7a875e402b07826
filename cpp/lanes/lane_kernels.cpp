// The lane kernels for one instruction set: compiled once per set (CMakeLists.txt) with its
// -m flags, AUVTRACK_LANE_ARCH naming the xsimd architecture and AUVTRACK_LANE_ENTRY the entry
// point that dispatch.cpp calls. Explicit instantiations: the two laws times the two vehicle
// shortcuts (diagonal and restoring-free, or general), nothing else.
#include "kernels.hpp"
#include "lane_loop.hpp"

#if !defined(AUVTRACK_LANE_ARCH) || !defined(AUVTRACK_LANE_ENTRY)
#error "compile lane_kernels.cpp with AUVTRACK_LANE_ARCH and AUVTRACK_LANE_ENTRY defined"
#endif

namespace auvtrack::lanes::kernels {

void AUVTRACK_LANE_ENTRY(Law law, Feedforward feedforward, bool general, const LaneRun* runs,
                         int count, const LaneOptions& options, ReferenceFn reference, StopFn stop,
                         void* stop_context) noexcept {
  run_group_of<xsimd::batch<double, AUVTRACK_LANE_ARCH>>(law, feedforward, general, runs, count,
                                                         options, reference, stop, stop_context);
}

}  // namespace auvtrack::lanes::kernels
