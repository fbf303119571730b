tendril_layer(statics SOURCES energy.cpp actuation.cpp wrench.cpp uncertainty_table.cpp
  DEPS tendril::kinematics)
