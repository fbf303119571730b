tendril_layer(model SOURCES robot.cpp DEPS tendril::math)
