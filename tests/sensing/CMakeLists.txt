tendril_test(sensing_test
  SOURCES screw_test.cpp pose_rate_test.cpp smd_test.cpp displacement_test.cpp contact_location_test.cpp
          collision_test.cpp collision_log_test.cpp jfd_test.cpp force_location_test.cpp
  DEPS tendril::sensing)
tendril_test(sensing_mapping_test SOURCES mapping_test.cpp DEPS tendril::sensing)
