# Built-in experiments of the app layer on the plant (small fixed-seed versions of the sweeps).
# collision-stats and contact-estimation; the trial harness is src/app/experiments/collision_common.hpp.
tendril_test(experiments_collision_stats_test SOURCES collision_stats_test.cpp DEPS tendril::app tendril::model LABEL scenario)
target_include_directories(experiments_collision_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/src/app)
# shape-estimation and stiffness-imaging (Ch. V mapping, docs/mapping.md), and the scenario
# schema of their soft phantoms and probe.
tendril_test(experiments_mapping_test SOURCES mapping_test.cpp DEPS tendril::app tendril::model LABEL scenario)
tendril_test(experiments_soft_scenario_test SOURCES soft_scenario_test.cpp DEPS tendril::app tendril::model)
# Algorithm 5's contact models on the plant (fixed seeds).
tendril_test(experiments_contact_location_plant_test SOURCES contact_location_plant_test.cpp DEPS tendril::app tendril::model LABEL scenario)
target_include_directories(experiments_contact_location_plant_test PRIVATE ${PROJECT_SOURCE_DIR}/src/app)
