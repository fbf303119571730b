#pragma once
// Counts heap allocations of the calling thread, for tests and benchmarks that must show a
// tick allocates nothing. Linking tendril::alloc_counter replaces the global operator new.

#include <cstdint>

namespace tendril::testing {

/// Number of operator new calls made by this thread so far.
std::uint64_t allocation_count();

/// Counts the allocations made between construction and count().
class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count()) {}
  std::uint64_t count() const { return allocation_count() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace tendril::testing
