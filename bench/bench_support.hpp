#pragma once
// Shared helpers for the built-in benchmarks: allocation counters reported per call.

#include <benchmark/benchmark.h>

#include <cstdint>

#include "tendril/testing/alloc_counter.hpp"

namespace tendril::bench {

/// Reports allocations per iteration as the counter "allocations_per_call".
inline void report_allocations(benchmark::State& state, std::uint64_t allocations) {
  state.counters["allocations_per_call"] =
      benchmark::Counter(static_cast<double>(allocations) / static_cast<double>(state.iterations()));
}

}  // namespace tendril::bench
