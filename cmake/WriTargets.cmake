# wri_add_module(NAME name SOURCES ... DEPENDS ...): one library per module, aliased wri::name,
# public headers under <module>/include/wri/<module>/, exported for find_package(wri).
function(wri_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  add_library(wri_${M_NAME} ${M_SOURCES})
  add_library(wri::${M_NAME} ALIAS wri_${M_NAME})
  set_target_properties(wri_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME wri_${M_NAME}
                                                POSITION_INDEPENDENT_CODE ON)
  target_compile_features(wri_${M_NAME} PUBLIC cxx_std_17)
  target_compile_options(wri_${M_NAME} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
  target_include_directories(wri_${M_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(wri_${M_NAME} PUBLIC ${M_PUBLIC_DEPENDS} PRIVATE ${M_PRIVATE_DEPENDS})
  install(TARGETS wri_${M_NAME} EXPORT wriTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# wri_test_modules(file OUT): the wri modules whose public headers `file` includes ("wri/<module>/..."),
# directly or through a header of its own folder ("name.hpp", one level deep).
function(wri_test_modules file out)
  get_filename_component(dir ${file} DIRECTORY)
  file(STRINGS ${file} lines REGEX "^#include \"")
  set(modules "")
  foreach(line ${lines})
    if(line MATCHES "^#include \"wri/([a-z_]+)/")
      list(APPEND modules ${CMAKE_MATCH_1})
    elseif(line MATCHES "^#include \"([A-Za-z0-9_]+\\.hpp)\"" AND EXISTS ${dir}/${CMAKE_MATCH_1})
      file(STRINGS ${dir}/${CMAKE_MATCH_1} local REGEX "^#include \"wri/")
      foreach(l ${local})
        if(l MATCHES "^#include \"wri/([a-z_]+)/")
          list(APPEND modules ${CMAKE_MATCH_1})
        endif()
      endforeach()
    endif()
  endforeach()
  list(REMOVE_DUPLICATES modules)
  set(${out} ${modules} PARENT_SCOPE)
endfunction()

# wri_add_test_file(file.cpp [LIBS ...] [SOLVERS s...]): one executable and one CTest entry per test
# file. It links the wri modules it includes (wri_test_modules) and LIBS, nothing else, so a unit test
# of one module compiles against that module alone. A test named test_<solver>... for one of SOLVERS
# may include no other solver's headers: configure fails, naming the header's module.
function(wri_add_test_file file)
  cmake_parse_arguments(T "" "" "LIBS;LABELS;SOLVERS" ${ARGN})
  get_filename_component(name ${file} NAME_WE)
  wri_test_modules(${file} modules)
  foreach(solver ${T_SOLVERS})
    if(name MATCHES "^test_${solver}($|_)")
      foreach(m ${modules})
        if(NOT m STREQUAL solver AND m IN_LIST T_SOLVERS)
          message(FATAL_ERROR "${file} tests wri::${solver} and includes wri/${m}/ headers: a solver's unit tests "
                              "use that solver and wri::core only (cross-checks belong in validation tests).")
        endif()
      endforeach()
    endif()
  endforeach()
  list(TRANSFORM modules PREPEND "wri::")
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE ${modules} ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  add_test(NAME ${name} COMMAND ${name})
  set(env "WRI_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET wri)
    list(APPEND env "WRI_BINARY=$<TARGET_FILE:wri>")
  endif()
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       ENVIRONMENT "${env}")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# wri_check_independent(TARGETS t...): the solvers share nothing but the model (wri::core), so a
# cross-check between two of them means something. Configure fails when one of TARGETS links
# (directly, publicly or privately) another one of them.
function(wri_check_independent)
  cmake_parse_arguments(C "" "" "TARGETS" ${ARGN})
  foreach(t ${C_TARGETS})
    get_target_property(direct wri_${t} LINK_LIBRARIES)
    get_target_property(interface wri_${t} INTERFACE_LINK_LIBRARIES)
    foreach(other ${C_TARGETS})
      if(NOT other STREQUAL t)
        foreach(lib IN LISTS direct interface)
          if(lib MATCHES "(^|[^A-Za-z_])(wri::${other}|wri_${other})([^A-Za-z_]|$)")
            message(FATAL_ERROR "wri::${t} links wri::${other} (${lib}): the solvers may depend on wri::core only, "
                                "so that cross-checks between them share nothing but the model. Move what both need "
                                "into core/.")
          endif()
        endforeach()
      endif()
    endforeach()
  endforeach()
endfunction()

# wri_check_not_linked(LIBRARY l BY t...): a layer above the solvers (it may link them) stays above
# them: configure fails when one of BY links (directly, publicly or privately) wri::l.
function(wri_check_not_linked)
  cmake_parse_arguments(C "" "LIBRARY" "BY" ${ARGN})
  foreach(t ${C_BY})
    get_target_property(direct wri_${t} LINK_LIBRARIES)
    get_target_property(interface wri_${t} INTERFACE_LINK_LIBRARIES)
    foreach(lib IN LISTS direct interface)
      if(lib MATCHES "(^|[^A-Za-z_])(wri::${C_LIBRARY}|wri_${C_LIBRARY})([^A-Za-z_]|$)")
        message(FATAL_ERROR "wri::${t} links wri::${C_LIBRARY} (${lib}): ${C_LIBRARY} is a layer on top of the "
                            "solvers, so a solver may not depend on it. Move what the solver needs into core/.")
      endif()
    endforeach()
  endforeach()
endfunction()
