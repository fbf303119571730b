tendril_test(statics_test
  SOURCES energy_test.cpp actuation_test.cpp wrench_test.cpp uncertainty_table_test.cpp
  DEPS tendril::statics)
