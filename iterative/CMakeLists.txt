file(GLOB WRI_ITERATIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NLopt: the FRF identification (src/frf_fit_loop.cpp) fits through this solver.
wri_add_module(NAME iterative SOURCES ${WRI_ITERATIVE_SOURCES}
               PUBLIC_DEPENDS wri::core PRIVATE_DEPENDS fmt::fmt NLopt::nlopt)
