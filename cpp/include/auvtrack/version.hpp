#pragma once
/// @file version.hpp
/// The library version. This file is the one place it is written: CMakeLists.txt (the CMake
/// project version) and pyproject.toml (the Python package version, through scikit-build-core's
/// regex provider) both read the three numbers below.

#define AUVTRACK_VERSION_MAJOR 0
#define AUVTRACK_VERSION_MINOR 1
#define AUVTRACK_VERSION_PATCH 0

#define AUVTRACK_VERSION_STRINGIFY_(x) #x
#define AUVTRACK_VERSION_STRINGIFY(x) AUVTRACK_VERSION_STRINGIFY_(x)
/// "MAJOR.MINOR.PATCH".
#define AUVTRACK_VERSION_STRING                                                          \
  AUVTRACK_VERSION_STRINGIFY(AUVTRACK_VERSION_MAJOR)                                     \
  "." AUVTRACK_VERSION_STRINGIFY(AUVTRACK_VERSION_MINOR) "." AUVTRACK_VERSION_STRINGIFY( \
      AUVTRACK_VERSION_PATCH)
