tendril_test(sim_statics_test SOURCES statics_test.cpp DEPS tendril::sim tendril::kinematics)
tendril_test(sim_contact_test SOURCES contact_test.cpp DEPS tendril::sim tendril::kinematics)
tendril_test(sim_sensors_test SOURCES sensors_test.cpp DEPS tendril::sim)
tendril_test(sim_plant_test SOURCES plant_test.cpp DEPS tendril::sim)
