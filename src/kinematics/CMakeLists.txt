tendril_layer(kinematics SOURCES segment.cpp constrained.cpp chain.cpp DEPS tendril::model)
