#pragma once
// Heap-allocation counting for the no-allocation tests of the hot paths (WBC tick, plan
// sampling, RobotModel::update, QP solve, CMA-ES generation). Linked into every test binary
// (tests/support/*.cc), so each binary has exactly one definition of the allocation functions.
//
// Every operator new is counted. Eigen allocates with malloc, not new, so in builds without
// sanitizers malloc/calloc/realloc are interposed too (forwarding to glibc's __libc_* entry
// points). Under ASan the sanitizer owns malloc and only operator new is counted:
// counts_malloc() says which.
namespace quadstep::testing {

// Counts the allocations made between construction and count().
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  long count() const;

 private:
  long start_;
};

// Whether malloc itself (and so Eigen) is counted in this build.
bool counts_malloc();

}  // namespace quadstep::testing
