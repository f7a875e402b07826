# The SIMD lanes of batches (lanes.hpp): dispatch.cpp (baseline flags), which picks a kernel at
# run time, and one object library per instruction set, each compiled from lane_kernels.cpp
# with its own fixed -m flags. No Python or pybind11 here, so ccache reuses these objects
# across the extension's builds for every Python version. Without xsimd, or off x86-64, or with
# AUVTRACK_LANES=OFF, only dispatch.cpp is built and every batch runs on the scalar path.
add_library(auvtrack_lanes STATIC dispatch.cpp)
target_include_directories(auvtrack_lanes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvtrack_lanes PUBLIC auvtrack::auvtrack PRIVATE auvtrack_warnings)
# Hidden visibility: nothing of the kernels is exported from the extension module that links
# them (lanes.hpp's functions are called from inside it).
set_target_properties(auvtrack_lanes PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set(AUVTRACK_HAVE_LANES OFF PARENT_SCOPE)

if(NOT AUVTRACK_LANES OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$"
   OR NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  return()
endif()
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp)
if(NOT XSIMD_INCLUDE_DIR)
  message(STATUS "auvtrack: xsimd not found (Debian: libxsimd-dev); batches run without SIMD lanes")
  return()
endif()

# -ffp-contract=off: no fused multiply-adds beyond the ones xsimd writes itself, so that the
# lanes round like the scalar path (which the baseline x86-64 build compiles without FMA).
set(lane_flags -ffp-contract=off)
set(lane_sets sse2 avx2 avx512)
set(lane_arch_sse2 xsimd::sse2)
set(lane_arch_avx2 xsimd::fma3<xsimd::avx2>)
set(lane_arch_avx512 xsimd::avx512f)
set(lane_march_sse2 -msse2)
set(lane_march_avx2 -mavx2 -mfma)
# (GCC 12 warns falsely about the _mm512_undefined_pd() operands inside its own
# avx512fintrin.h, which -Werror would turn into errors.)
set(lane_march_avx512 -mavx512f -mavx2 -mfma -Wno-uninitialized -Wno-maybe-uninitialized)

foreach(set ${lane_sets})
  add_library(auvtrack_lanes_${set} OBJECT lane_kernels.cpp)
  target_compile_definitions(auvtrack_lanes_${set} PRIVATE
    "AUVTRACK_LANE_ARCH=${lane_arch_${set}}" AUVTRACK_LANE_ENTRY=run_${set})
  target_compile_options(auvtrack_lanes_${set} PRIVATE ${lane_flags} ${lane_march_${set}})
  target_include_directories(auvtrack_lanes_${set} SYSTEM PRIVATE ${XSIMD_INCLUDE_DIR})
  target_link_libraries(auvtrack_lanes_${set} PRIVATE auvtrack::auvtrack auvtrack_warnings)
  set_target_properties(auvtrack_lanes_${set} PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_sources(auvtrack_lanes PRIVATE $<TARGET_OBJECTS:auvtrack_lanes_${set}>)
  string(TOUPPER ${set} SET)
  target_compile_definitions(auvtrack_lanes PRIVATE AUVTRACK_LANES_${SET})
endforeach()
set(AUVTRACK_HAVE_LANES ON PARENT_SCOPE)
