tendril_layer(math SOURCES so3.cpp DEPS Eigen3::Eigen)
