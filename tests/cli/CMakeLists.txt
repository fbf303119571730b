# Tests of the `tendril` command: they run the built binary and check exit codes, messages and
# the JSON of INTERFACES.md. Label "cli".
if(NOT TARGET tendril)
  return()
endif()
find_package(nlohmann_json 3.11 REQUIRED)

add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE tendril::model tendril::sensing nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE TENDRIL_BINARY="$<TARGET_FILE:tendril>"
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TENDRIL_HAS_BENCH=$<BOOL:${TENDRIL_BUILD_BENCHMARKS}>)
add_dependencies(cli_test tendril)
tendril_warnings(cli_test)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
