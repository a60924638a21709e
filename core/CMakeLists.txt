file(GLOB WRI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/numerics/*.cpp)
wri_add_module(NAME core SOURCES ${WRI_CORE_SOURCES}
               PUBLIC_DEPENDS nlohmann_json::nlohmann_json
               PRIVATE_DEPENDS fmt::fmt NLopt::nlopt
                               $<BUILD_INTERFACE:Eigen3::Eigen>)  # header-only: not exported
