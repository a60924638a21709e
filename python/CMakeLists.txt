# The Python module `wri` (docs/python.md): the package python/wri with the pybind11 extension
# wri._wri, laid out in the build folder as python/wri/ so that PYTHONPATH=<build>/python imports it.
# Needs Debian's pybind11-dev, python3-dev and python3-numpy; the tests python3-pytest.

# A sanitized build (CMAKE_CXX_FLAGS with -fsanitize=, .ci/run's build-asan and build-fuzz) would
# give an extension that an uninstrumented python3 cannot load (the sanitizer runtime must come
# first): AUTO leaves the module out there; the Release build tests it.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=" AND NOT WRI_BUILD_PYTHON STREQUAL "ON")
  message(STATUS "wri: the Python module is not built in a sanitized build (-fsanitize= in CMAKE_CXX_FLAGS)")
  return()
endif()

# The system's interpreter unless one is given (-DPython3_EXECUTABLE=...): Debian's python3 has the
# packages above; an interpreter earlier on PATH (pyenv, a virtualenv) usually has not.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.7 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  set(_why "")
  if(NOT Python3_Interpreter_FOUND)
    set(_why "no Python 3 interpreter (apt-get install python3)")
  elseif(NOT Python3_Development.Module_FOUND)
    set(_why "no Python headers for ${Python3_EXECUTABLE} (apt-get install python3-dev)")
  elseif(NOT Python3_NumPy_FOUND)
    set(_why "no NumPy for ${Python3_EXECUTABLE} (apt-get install python3-numpy)")
  else()
    set(_why "no pybind11 (apt-get install pybind11-dev)")
  endif()
  if(WRI_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "WRI_BUILD_PYTHON=ON, but the Python module cannot be built: ${_why}")
  endif()
  message(STATUS "wri: the Python module is not built: ${_why}")
  return()
endif()
message(STATUS "wri: building the Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

pybind11_add_module(wri_python src/module.cpp src/random.cpp src/calibrate.cpp src/modes.cpp src/body.cpp src/shock.cpp
                    src/structure.cpp)
target_link_libraries(wri_python PRIVATE wri::core wri::iterative wri::study wri::random wri::modal wri::calibration
                                         wri::validation wri::transient wri::structure fmt::fmt Python3::NumPy)
set(WRI_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/wri)
set_target_properties(wri_python PROPERTIES OUTPUT_NAME _wri LIBRARY_OUTPUT_DIRECTORY ${WRI_PYTHON_DIR})
target_compile_options(wri_python PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
file(GLOB WRI_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wri/*.py)
foreach(f ${WRI_PYTHON_SOURCES})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${WRI_PYTHON_DIR}/${n} COPYONLY)
endforeach()

# cmake --install: into <prefix>/lib/python3/dist-packages/wri, which is Debian's path for the
# system's python3 with the prefix /usr; with another prefix, point PYTHONPATH at that folder.
set(WRI_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the wri Python package (relative to the prefix, or absolute)")
install(TARGETS wri_python LIBRARY DESTINATION ${WRI_PYTHON_INSTALL_DIR}/wri)
install(FILES ${WRI_PYTHON_SOURCES} DESTINATION ${WRI_PYTHON_INSTALL_DIR}/wri)

# The cost of a call from Python against the C++ call (Google Benchmark, with the benchmarks).
if(WRI_BUILD_BENCH AND benchmark_FOUND)
  find_package(Python3 COMPONENTS Development.Embed QUIET)   # libpython, to embed the interpreter
endif()
if(WRI_BUILD_BENCH AND benchmark_FOUND AND TARGET Python3::Python)
  add_executable(bench_python bench/bench_python.cpp)
  target_link_libraries(bench_python PRIVATE wri::core wri::iterative wri::study pybind11::embed Python3::Python
                                             benchmark::benchmark)
  target_compile_definitions(bench_python PRIVATE WRI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  WRI_PYTHON_BUILD_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(bench_python wri_python)
endif()

if(WRI_BUILD_TESTS)
  set(env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "WRI_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
          "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET wri)
    list(APPEND env "WRI_BINARY=$<TARGET_FILE:wri>")
  endif()
  add_test(NAME test_python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(test_python PROPERTIES ENVIRONMENT "${env}" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # cmake --install into a scratch prefix, then import wri from there (python/tests/install_and_import.cmake)
  add_test(NAME test_python_install
           COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-test
                   -DPYTHON=${Python3_EXECUTABLE} -DCASE=${PROJECT_SOURCE_DIR}/validation/cases/typeB-masing23.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_and_import.cmake)
endif()
