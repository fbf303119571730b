find_package(nlohmann_json 3.11 REQUIRED)

# The report page bundle (web/): sets TENDRIL_REPORT_BUNDLE_CPP.
include(${PROJECT_SOURCE_DIR}/web/bundle.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/TendrilEmbed.cmake)
tendril_embed_texts(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp NAMESPACE tendril::app::detail PREFIX Scenario GLOB ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
tendril_embed_texts(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/builtin_master_data.cpp NAMESPACE tendril::app::detail PREFIX MasterData GLOB ${PROJECT_SOURCE_DIR}/scenarios/data/*.csv)

tendril_layer(app
  SOURCES
    report.cpp
    report_figure.cpp
    scenario.cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_master_data.cpp
    runner.cpp master_source.cpp simulation.cpp control_metrics.cpp collision_monitor.cpp collision_trial.cpp
    app_util.cpp experiment.cpp analysis_report.cpp
    force_control.cpp experiments/force_regulation.cpp experiments/csc_control.cpp
    experiments/collision_common.cpp experiments/collision_stats.cpp experiments/contact_estimation.cpp
    palpation.cpp hybrid_loop.cpp experiments/mapping_common.cpp experiments/mapping.cpp
    ${TENDRIL_REPORT_BUNDLE_CPP}
  DEPS tendril::math tendril::model tendril::kinematics tendril::statics tendril::control tendril::sensing tendril::hal tendril::sim
  PRIVATE_DEPS $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> yaml-cpp)
# The YAML readers shared with the robot loader (src/model/yaml_reader.hpp, not installed).
target_include_directories(tendril_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/model)
