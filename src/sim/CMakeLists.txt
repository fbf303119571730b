tendril_layer(sim SOURCES environment.cpp statics.cpp DEPS tendril::hal)
