#pragma once
// The entry points of the instruction-set builds of lane_kernels.cpp (see lanes.hpp's
// run_group, which chooses among them).
#include "lanes.hpp"

namespace auvtrack::lanes::kernels {

#define AUVTRACK_LANE_KERNEL(name)                                                          \
  void name(Law law, Feedforward feedforward, bool general, const LaneRun* runs, int count, \
            const LaneOptions& options, ReferenceFn reference, StopFn stop,                 \
            void* stop_context) noexcept
AUVTRACK_LANE_KERNEL(run_sse2);
AUVTRACK_LANE_KERNEL(run_avx2);
AUVTRACK_LANE_KERNEL(run_avx512);
#undef AUVTRACK_LANE_KERNEL

}  // namespace auvtrack::lanes::kernels
