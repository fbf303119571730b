find_package(nlohmann_json 3.11 REQUIRED)

# The demo report fixture (kinematics only): used by the unit tests and the browser test.
add_library(tendril_report_fixture STATIC report_fixture.cpp)
target_link_libraries(tendril_report_fixture PUBLIC tendril::app tendril::kinematics tendril::model)
tendril_warnings(tendril_report_fixture)

tendril_test(app_report_test SOURCES report_test.cpp
  DEPS tendril_report_fixture nlohmann_json::nlohmann_json)

# report_demo RUN_DIR writes the demo report (also handy for looking at the page by hand).
add_executable(report_demo report_demo.cpp)
target_link_libraries(report_demo PRIVATE tendril_report_fixture)
tendril_warnings(report_demo)

# Browser test: headless Chromium (Debian's /usr/bin/chromium) driven by playwright-core from
# the build tree's node_modules. Screenshots land in <build>/tests/app/browser/.
get_property(tendril_node_modules GLOBAL PROPERTY TENDRIL_REPORT_NODE_MODULES)
if(tendril_node_modules)
  find_program(TENDRIL_CHROMIUM NAMES chromium chromium-browser)
  if(NOT TENDRIL_CHROMIUM)
    set(TENDRIL_CHROMIUM /usr/bin/chromium)  # the test reports itself skipped if it is missing
  endif()
  set(browser_out ${CMAKE_CURRENT_BINARY_DIR}/browser)
  add_test(NAME app.report.browser
    COMMAND ${TENDRIL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.mjs
      --demo $<TARGET_FILE:report_demo> --out ${browser_out}
      --modules ${tendril_node_modules} --chromium ${TENDRIL_CHROMIUM})
  set_tests_properties(app.report.browser PROPERTIES
    LABELS browser TIMEOUT 240 SKIP_RETURN_CODE 77
    ATTACHED_FILES "${browser_out}/report.png;${browser_out}/replay.png")
endif()

tendril_test(app_scenario_test SOURCES scenario_test.cpp DEPS tendril::app tendril::kinematics tendril::model)

tendril_test(app_runner_test SOURCES runner_test.cpp DEPS tendril::app tendril::kinematics)

# Ch. III / VI control experiments on the plant (issue 6): CSC phase lag, quintic, disturbance,
# telemanipulation and the resectoscope fixture.
tendril_test(app_control_scenarios_test SOURCES control_scenarios_test.cpp DEPS tendril::app LABEL scenario)

tendril_test(app_collision_runner_test SOURCES collision_runner_test.cpp DEPS tendril::app tendril::kinematics tendril::model)

tendril_test(app_experiment_test SOURCES experiment_test.cpp DEPS tendril::app nlohmann_json::nlohmann_json)
# Ch. IV collision scenarios on the plant (online SMD/JFD in the runner).
tendril_test(app_collision_scenarios_test SOURCES collision_scenarios_test.cpp DEPS tendril::app LABEL scenario)

# Ch. V force regulation on the plant: calibration scan, force steps, estimator calibration.
tendril_test(app_force_control_test SOURCES force_control_test.cpp DEPS tendril::app tendril::model LABEL scenario)

# Hybrid motion/force control in the runner (controller.type hybrid, issue 8): schema, tick.
tendril_test(app_hybrid_runner_test SOURCES hybrid_runner_test.cpp DEPS tendril::app tendril::model)
# ... and on the plant: the force-step and palpation-scan scenarios and their figures.
tendril_test(app_hybrid_scenarios_test SOURCES hybrid_scenarios_test.cpp DEPS tendril::app LABEL scenario)
