tendril_test(hal_robot_interface_test SOURCES robot_interface_test.cpp DEPS tendril::hal)
