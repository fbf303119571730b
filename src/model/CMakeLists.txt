# The built-in presets are the files of robots/ compiled in (single source of truth): every
# robots/<name>.yaml becomes preset <name>, its text embedded in a generated builtin_robots.cpp
# (kBuiltinRobotNames, kBuiltinRobotYaml, kNumBuiltinRobots in tendril::model::detail).
include(${PROJECT_SOURCE_DIR}/cmake/TendrilEmbed.cmake)
set(tendril_generated ${CMAKE_CURRENT_BINARY_DIR}/builtin_robots.cpp)
tendril_embed_texts(OUTPUT ${tendril_generated} NAMESPACE tendril::model::detail PREFIX Robot
  GLOB ${PROJECT_SOURCE_DIR}/robots/*.yaml)

# yaml-cpp is PRIVATE: no public header includes it, so consumers of the installed package need
# no yaml-cpp headers (the static library still links it, hence find_dependency in the config).
tendril_layer(model SOURCES robot.cpp loader.cpp yaml_reader.cpp ${tendril_generated}
  DEPS tendril::math PRIVATE_DEPS yaml-cpp)
