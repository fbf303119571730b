#include "bench_support.hpp"
