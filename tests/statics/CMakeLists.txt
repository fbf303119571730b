tendril_test(statics_test
  SOURCES energy_test.cpp actuation_test.cpp wrench_test.cpp uncertainty_table_test.cpp
  DEPS tendril::statics)
# The lever beyond constant curvature, checked against the Cosserat plant (sim: tests only).
tendril_test(statics_loaded_shape_test
  SOURCES loaded_shape_test.cpp
  DEPS tendril::statics tendril::sim)
