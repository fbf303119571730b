tendril_layer(kinematics SOURCES segment.cpp constrained.cpp chain.cpp from_pose.cpp DEPS tendril::model)
