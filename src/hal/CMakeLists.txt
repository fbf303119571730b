tendril_layer(hal SOURCES robot_interface.cpp DEPS tendril::model)
