tendril_test(math_test SOURCES math_test.cpp DEPS tendril::math)
tendril_test(math_signal_test SOURCES signal_test.cpp DEPS tendril::math)
