find_package(GTest REQUIRED)
include(GoogleTest)

# tendril_test(NAME SOURCES ... DEPS ... [LABEL label]): one GoogleTest executable, registered
# with CTest. LABEL defaults to `unit`; tests that run the plant for seconds of simulated time
# use `scenario` (release stage of CI only, not under the sanitizers).
function(tendril_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} tendril::alloc_counter GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tendril_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_LABEL} TIMEOUT 600)
endfunction()

foreach(layer math model kinematics statics hal sim control sensing app experiments cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
