cmake_minimum_required(VERSION 3.25)
project(tendril VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TENDRIL_BUILD_TESTS "Build the unit tests" ON)
option(TENDRIL_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(TENDRIL_BUILD_APPS "Build the tendril command" ON)
option(TENDRIL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

include(GNUInstallDirs)
include(cmake/TendrilHelpers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

add_subdirectory(src)
if(TENDRIL_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(TENDRIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Installed package: find_package(tendril) gives the tendril:: targets.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tendrilTargets NAMESPACE tendril:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tendril)
configure_package_config_file(cmake/tendrilConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tendrilConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tendril)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tendrilConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tendrilConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tendrilConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tendril)
