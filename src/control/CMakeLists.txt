tendril_layer(control SOURCES teleop.cpp redundancy.cpp motion.cpp DEPS tendril::kinematics)
