tendril_layer(math SOURCES so3.cpp trajectory.cpp signal.cpp DEPS Eigen3::Eigen)
