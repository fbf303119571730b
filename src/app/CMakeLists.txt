find_package(nlohmann_json 3.11 REQUIRED)

# The report page bundle (web/): sets TENDRIL_REPORT_BUNDLE_CPP.
include(${PROJECT_SOURCE_DIR}/web/bundle.cmake)

tendril_layer(app
  SOURCES
    report.cpp
    report_figure.cpp
    ${TENDRIL_REPORT_BUNDLE_CPP}
  DEPS tendril::math
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_include_directories(tendril_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
