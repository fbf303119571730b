# The `tendril` command. Every apps/tendril/*.cpp is compiled in; a subcommand is one
# cmd_<name>.cpp that registers itself (apps/tendril/command.hpp), so adding one edits no
# shared file. It links every tendril:: layer that exists.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

file(GLOB TENDRIL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tendril/*.cpp)
if(NOT TENDRIL_BUILD_BENCHMARKS)
  list(FILTER TENDRIL_APP_SOURCES EXCLUDE REGEX "/cmd_bench\\.cpp$")
endif()

add_executable(tendril ${TENDRIL_APP_SOURCES})
target_include_directories(tendril PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tendril)
target_compile_definitions(tendril PRIVATE TENDRIL_VERSION="${PROJECT_VERSION}"
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(tendril PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json
  tendril::alloc_counter)
foreach(layer math model kinematics statics hal sim control sensing app)
  if(TARGET tendril::${layer})
    target_link_libraries(tendril PRIVATE tendril::${layer})
  endif()
endforeach()
if(TENDRIL_BUILD_BENCHMARKS)
  # Defined later in bench/; the built-in benchmarks run in-process under `tendril bench`.
  target_link_libraries(tendril PRIVATE tendril_benchmarks)
endif()
tendril_warnings(tendril)
# build/tendril: the binary sits at the root of the build folder.
set_target_properties(tendril PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS tendril RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
