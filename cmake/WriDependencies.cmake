# Every dependency comes from a Debian package. When one is missing, configuration stops and names
# the package to install: a package found by CMake is also checked to provide the header wri
# includes (Debian's libnlopt-dev, say, has a CMake config and nlopt.h but not nlopt.hpp, which is
# in libnlopt-cxx-dev; without this check the error would come late, from the compiler, naming no
# package). tools/check-deps.sh checks the same list the other way round: every header the build
# read belongs to a package that .ci/deps installs.
include(CheckIncludeFileCXX)

# wri_require(<find_package name> <Debian package> [HEADER <header> TARGET <imported target>]
#             [find_package arguments...])
macro(wri_require package debian)
  cmake_parse_arguments(_wri_req "" "HEADER;TARGET" "" ${ARGN})
  find_package(${package} ${_wri_req_UNPARSED_ARGUMENTS} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "wri needs ${package}, which was not found. "
                        "On Debian install it with: apt-get install ${debian}")
  endif()
  if(_wri_req_HEADER)
    wri_require_header(${_wri_req_HEADER} ${_wri_req_TARGET} ${debian})
  endif()
endmacro()

# Compiles `#include <header>` against the imported target; on failure names the Debian package.
# The result is not cached when it fails, so installing the package and configuring again works.
function(wri_require_header header target debian)
  string(MAKE_C_IDENTIFIER "WRI_HAVE_${header}" var)
  set(CMAKE_REQUIRED_LIBRARIES ${target})
  set(CMAKE_REQUIRED_QUIET ON)
  check_include_file_cxx(${header} ${var})
  if(NOT ${var})
    unset(${var} CACHE)
    message(FATAL_ERROR "wri needs the header <${header}> (from ${target}), which was not found. "
                        "On Debian install it with: apt-get install ${debian}")
  endif()
endfunction()

wri_require(fmt libfmt-dev HEADER fmt/format.h TARGET fmt::fmt)
wri_require(nlohmann_json nlohmann-json3-dev HEADER nlohmann/json.hpp TARGET nlohmann_json::nlohmann_json 3.2)
# Debian splits NLopt: the C library, header and CMake config in libnlopt-dev, the C++ header
# nlopt.hpp (which wri uses) in libnlopt-cxx-dev.
wri_require(NLopt "libnlopt-cxx-dev" HEADER nlopt.hpp TARGET NLopt::nlopt)
# Eigen is header-only and used inside core/src and hbm/src only (never in a public header).
wri_require(Eigen3 libeigen3-dev HEADER Eigen/Dense TARGET Eigen3::Eigen 3.3 NO_MODULE)

find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "wri needs pkg-config to find FFTW3. On Debian install it with: apt-get install pkg-config")
endif()
pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
if(NOT FFTW3_FOUND)
  message(FATAL_ERROR "wri needs FFTW3, which was not found. On Debian install it with: apt-get install libfftw3-dev")
endif()
wri_require_header(fftw3.h PkgConfig::FFTW3 libfftw3-dev)

if(WRI_BUILD_APPS)
  wri_require(CLI11 libcli11-dev HEADER CLI/CLI.hpp TARGET CLI11::CLI11)
  # The program draws its plots with gnuplot at run time: not needed to build, so only a warning.
  find_program(WRI_GNUPLOT gnuplot)
  if(NOT WRI_GNUPLOT)
    message(WARNING "gnuplot was not found: wri builds, but --plot and `wri validate` will refuse, and "
                    "the tests that draw will skip. On Debian install it with: apt-get install gnuplot-nox")
  endif()
endif()
if(WRI_BUILD_TESTS)
  wri_require(GTest libgtest-dev HEADER gtest/gtest.h TARGET GTest::gtest)
endif()
if(WRI_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(FATAL_ERROR "WRI_BUILD_BENCH is ON (the default) and Google Benchmark was not found. "
                        "On Debian install it with: apt-get install libbenchmark-dev "
                        "(or configure with -DWRI_BUILD_BENCH=OFF to build without bench/)")
  endif()
  wri_require_header(benchmark/benchmark.h benchmark::benchmark libbenchmark-dev)
endif()
