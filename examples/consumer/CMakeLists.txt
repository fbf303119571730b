# A project that uses an installed Tendril: configure with
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(tendril_consumer LANGUAGES CXX)

find_package(tendril REQUIRED)

add_executable(tendril_consumer main.cpp)
# The imported targets carry their include directories and dependencies (Eigen, yaml-cpp).
target_link_libraries(tendril_consumer PRIVATE tendril::kinematics)
target_compile_options(tendril_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
