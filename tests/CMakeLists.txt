find_package(GTest REQUIRED)
include(GoogleTest)

# tendril_test(NAME SOURCES ... DEPS ...): one GoogleTest executable, registered with CTest.
function(tendril_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} tendril::alloc_counter GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tendril_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

foreach(layer math model kinematics statics hal sim control sensing app cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
