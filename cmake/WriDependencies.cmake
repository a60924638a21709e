# Every dependency comes from a Debian package. When one is missing, say which package to install.
macro(wri_require package debian)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "wri needs ${package}, which was not found. "
                        "On Debian install it with: apt-get install ${debian}")
  endif()
endmacro()

wri_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
wri_require(fmt libfmt-dev)
wri_require(nlohmann_json nlohmann-json3-dev 3.2)
wri_require(NLopt libnlopt-dev)
wri_require(Spectra libspectra-dev)

find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "wri needs pkg-config to find FFTW3. On Debian install it with: apt-get install pkg-config")
endif()
pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
if(NOT FFTW3_FOUND)
  message(FATAL_ERROR "wri needs FFTW3, which was not found. On Debian install it with: apt-get install libfftw3-dev")
endif()

if(WRI_BUILD_APPS)
  wri_require(CLI11 libcli11-dev)
endif()
if(WRI_BUILD_TESTS)
  wri_require(GTest libgtest-dev)
endif()
find_package(benchmark QUIET)   # optional: bench/ is built only when libbenchmark-dev is there
