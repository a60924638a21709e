file(GLOB WRI_HBM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# wri::iterative is public: the excitation description (iterative/excitation.hpp) is shared.
wri_add_module(NAME hbm SOURCES ${WRI_HBM_SOURCES}
               PUBLIC_DEPENDS wri::core PRIVATE_DEPENDS PkgConfig::FFTW3 fmt::fmt
                               $<BUILD_INTERFACE:Eigen3::Eigen>)  # header-only: not exported
