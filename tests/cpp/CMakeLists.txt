# C++ tests (GoogleTest from Debian's libgtest-dev, found with find_package; nothing fetched).
find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test_<concept>.cpp keeps translation units small (2-core machines).
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# sanitizable_tests: every test executable that AddressSanitizer can run, i.e. all but those
# that replace malloc and operator new to count allocations (they include
# allocation_counter.hpp; ASan brings its own allocator), listed in malloc_hook_tests.txt.
# tools/run_sanitizers.sh builds this one target: make builds the tests of one target in
# parallel, while the targets named to one `cmake --build --target a b ...` are built one
# after the other (CMake's top-level Makefile is .NOTPARALLEL), which made that build serial.
add_custom_target(sanitizable_tests)
set(malloc_hook_tests "")
foreach(source ${test_sources})
  get_filename_component(target ${source} NAME_WE)
  string(REPLACE "test_" "" name ${target})
  if(name STREQUAL "lanes" AND NOT AUVTRACK_HAVE_LANES)
    continue()  # no SIMD lanes in this build (cpp/lanes/CMakeLists.txt)
  endif()
  add_executable(test_${name} ${source})
  target_link_libraries(test_${name} PRIVATE auvtrack::auvtrack auvtrack_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60)
  file(READ ${source} test_text)
  string(FIND "${test_text}" "#include \"allocation_counter.hpp\"" hooks_malloc)
  if(hooks_malloc EQUAL -1)
    add_dependencies(sanitizable_tests test_${name})
  else()
    list(APPEND malloc_hook_tests test_${name})
  endif()
endforeach()
string(REPLACE ";" " " malloc_hook_tests "${malloc_hook_tests}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/malloc_hook_tests.txt
     CONTENT "${malloc_hook_tests}\n" @ONLY)
# The SIMD lanes against the scalar path, on every path the CPU supports.
if(AUVTRACK_HAVE_LANES)
  target_link_libraries(test_lanes PRIVATE auvtrack_lanes)
  target_include_directories(test_lanes SYSTEM PRIVATE ${XSIMD_INCLUDE_DIR})
endif()
# Eigen's run-time allocation guard, used by test_no_heap to prove the hot path never allocates.
target_compile_definitions(test_no_heap PRIVATE EIGEN_RUNTIME_NO_MALLOC)

# The C++ quickstart of README.md, compiled and run exactly as printed there.
file(READ ${PROJECT_SOURCE_DIR}/README.md readme)
string(REGEX MATCH "```cpp\n([^`]*)```" readme_cpp "${readme}")
set(readme_source ${CMAKE_CURRENT_BINARY_DIR}/readme_quickstart.cpp)
# file(CONFIGURE) rewrites the file only when the snippet changed, so that it is not rebuilt on
# every configure.
file(CONFIGURE OUTPUT ${readme_source} CONTENT "${CMAKE_MATCH_1}" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
add_executable(readme_quickstart ${readme_source})
target_link_libraries(readme_quickstart PRIVATE auvtrack::auvtrack auvtrack_warnings)
add_test(NAME readme_quickstart COMMAND readme_quickstart)
add_dependencies(sanitizable_tests readme_quickstart)
# Final position error of Controller 2+ on the helix after 20 s: a fraction of a millimetre.
set_tests_properties(readme_quickstart PROPERTIES PASS_REGULAR_EXPRESSION "^0\\.000[0-9]+")

# The "your own controller in C++" example of docs/controllers.md, compiled and run with simulate.
add_executable(own_controller_example ${PROJECT_SOURCE_DIR}/examples/own_controller/own_controller.cpp)
target_link_libraries(own_controller_example PRIVATE auvtrack::auvtrack auvtrack_warnings)
add_test(NAME own_controller_example COMMAND own_controller_example)
add_dependencies(sanitizable_tests own_controller_example)
# It tracks the helix to well under a millimetre after 40 s.
set_tests_properties(own_controller_example PROPERTIES PASS_REGULAR_EXPRESSION "diverged=0 final position error 0\\.000[0-9]+ m")

# The ziggurat tables of normal_random.hpp are what tools/generate_normal_tables.py computes
# (decimal arithmetic, standard library only); test_normal_random recomputes them in C++.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME normal_tables_generated
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/generate_normal_tables.py --check)
endif()
