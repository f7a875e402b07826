# The Python extension module auvtrack._core (one source file per bound concept).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG REQUIRED)

# One binding unit per registered controller, generated from the X(Class, "key") lines of
# registry.hpp's AUVTRACK_BUILTIN_CONTROLLERS (module.cpp calls them from the same list).
set(registry_header ${PROJECT_SOURCE_DIR}/cpp/include/auvtrack/registry.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${registry_header})
file(READ ${registry_header} registry_text)
# (MATCHALL rather than file(STRINGS): the macro's lines end in a backslash, which would escape
# the list separators.)
string(REGEX MATCHALL "\n  X\\([A-Za-z0-9_]+, \"[^\"]*\"\\)" registry_lines "${registry_text}")
set(controller_sources)
foreach(line ${registry_lines})
  string(REGEX REPLACE "^\n  X\\(([A-Za-z0-9_]+),.*" "\\1" controller_class "${line}")
  set(source ${CMAKE_CURRENT_BINARY_DIR}/bind_controller_${controller_class}.cpp)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/bind_controller.cpp.in ${source} @ONLY)
  list(APPEND controller_sources ${source})
endforeach()

pybind11_add_module(_core
  module.cpp
  bind_interrupt.cpp
  bind_so3.cpp
  bind_vehicle.cpp
  bind_trajectories.cpp
  bind_controllers.cpp
  bind_user_controllers.cpp
  bind_thrusters.cpp
  bind_waypoints.cpp
  bind_sampled_trajectory.cpp
  bind_scenario.cpp
  bind_batch.cpp
  ${controller_sources})
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)  # bind_batch.cpp runs simulations on std::threads
# The SIMD lane kernels of the batch (cpp/lanes: their own library, built without Python).
target_link_libraries(_core PRIVATE auvtrack::auvtrack auvtrack_lanes auvtrack_warnings
  Threads::Threads)
target_compile_definitions(_core PRIVATE AUVTRACK_VERSION_INFO="${PROJECT_VERSION}")
install(TARGETS _core DESTINATION auvtrack)
