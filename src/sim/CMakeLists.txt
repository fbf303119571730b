tendril_layer(sim SOURCES environment.cpp statics.cpp sensors.cpp plant.cpp DEPS tendril::hal)
