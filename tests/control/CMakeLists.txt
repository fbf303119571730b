tendril_test(control_test SOURCES teleop_test.cpp redundancy_test.cpp DEPS tendril::control)
