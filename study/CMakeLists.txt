# Studies: frequency sweeps of a system by every solver on one row and report format, streamed
# (wri sweep, predict and batch call this), a flexible structure reduced by wri::structure among them
# (its sweep, and its shock through wri::transient).
# Depends on the solvers; nothing depends on it but apps.
file(GLOB WRI_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
wri_add_module(NAME study SOURCES ${WRI_STUDY_SOURCES}
               PUBLIC_DEPENDS wri::core wri::iterative wri::structure wri::transient PRIVATE_DEPENDS wri::hbm wri::ruzicka fmt::fmt NLopt::nlopt)
