# Linear analysis of a rigid body on many isolators: modes at the stuck, slipping or a given stiffness
# of each isolator axis, effective masses, MAC, and the linear forced response (the closed form the
# nonlinear solvers are checked against). Depends on wri::core only (docs/multibody.md).
file(GLOB WRI_MODAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
wri_add_module(NAME modal SOURCES ${WRI_MODAL_SOURCES}
               PUBLIC_DEPENDS wri::core
               PRIVATE_DEPENDS fmt::fmt $<BUILD_INTERFACE:Eigen3::Eigen>)  # header-only: not exported
