# The validation harness library (cross-checks, report). Canonical cases live in cases/.
file(GLOB WRI_VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
wri_add_module(NAME validation SOURCES ${WRI_VALIDATION_SOURCES}
               PUBLIC_DEPENDS wri::core wri::iterative wri::hbm wri::ruzicka wri::random wri::modal wri::transient
                              wri::calibration  # the identification oracle; the FRF fit's HBM check
               PRIVATE_DEPENDS fmt::fmt)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wri/cases)
