# Calibration: measured data -> a model, by one effect-selection engine (src/engine.cpp: held-out
# evidence, the paired test, Effect / Rejected and their report) with two front ends: material
# tests (characterisation tables and raw sine-test loops; material*.cpp, loop_analysis.cpp,
# identification.cpp) and system frequency responses (frf_fit*.cpp, which fit through the iterative
# solver). A study layer on top of a solver: no solver links it.
file(GLOB WRI_CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
wri_add_module(NAME calibration SOURCES ${WRI_CALIBRATION_SOURCES}
               PUBLIC_DEPENDS wri::core wri::iterative
               PRIVATE_DEPENDS fmt::fmt NLopt::nlopt $<BUILD_INTERFACE:Eigen3::Eigen>)  # header-only: not exported
