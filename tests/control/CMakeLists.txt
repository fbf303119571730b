tendril_test(control_test SOURCES teleop_test.cpp redundancy_test.cpp DEPS tendril::control)
tendril_test(control_hybrid_test SOURCES hybrid_test.cpp DEPS tendril::control)
tendril_test(control_teleop_loop_test SOURCES teleop_loop_test.cpp DEPS tendril::control tendril::kinematics tendril::model)
