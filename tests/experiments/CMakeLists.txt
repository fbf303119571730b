# Built-in experiments of the app layer on the plant (small fixed-seed versions of the sweeps).
# collision-stats and contact-estimation; the trial harness is src/app/experiments/collision_common.hpp.
tendril_test(experiments_collision_stats_test SOURCES collision_stats_test.cpp DEPS tendril::app tendril::model LABEL scenario)
target_include_directories(experiments_collision_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/src/app)
