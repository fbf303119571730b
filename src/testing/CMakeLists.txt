# Allocation counting for tests, benchmarks and `tendril bench`; an OBJECT library so the
# replacement operator new is always linked in. Not installed: not part of the API.
add_library(tendril_alloc_counter OBJECT alloc_counter.cpp)
add_library(tendril::alloc_counter ALIAS tendril_alloc_counter)
target_include_directories(tendril_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR}/include)
tendril_warnings(tendril_alloc_counter)
