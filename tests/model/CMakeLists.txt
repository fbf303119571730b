tendril_test(model_loader_test SOURCES loader_test.cpp DEPS tendril::model)
tendril_test(model_robot_test SOURCES robot_test.cpp DEPS tendril::model)
