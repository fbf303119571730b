tendril_layer(control SOURCES teleop.cpp redundancy.cpp motion.cpp hybrid.cpp DEPS tendril::statics)
