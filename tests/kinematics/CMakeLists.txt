tendril_test(kinematics_test
  SOURCES segment_test.cpp chain_test.cpp constrained_test.cpp from_pose_test.cpp
  DEPS tendril::kinematics)
