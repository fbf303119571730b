tendril_layer(sensing
  SOURCES screw.cpp pose_rate.cpp smd.cpp displacement.cpp jfd.cpp contact_location.cpp force_location.cpp reaction.cpp collision.cpp
    synthetic.cpp collision_log.cpp mapping.cpp
  DEPS tendril::kinematics tendril::statics)
