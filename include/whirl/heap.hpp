#pragma once
/// \file heap.hpp
/// The C allocator set up for whirl's sparse factorisations (docs/fe-scaling.md).

namespace whirl {

/// UMFPACK allocates its LU factors anew at every factorisation. Above glibc's mmap
/// threshold (32 MB at most) each is a fresh mapping whose every page faults in: that was a
/// quarter of the sparse Hopf search's CPU time at 10^4 DOFs. This keeps large blocks in the
/// heap and the heap untrimmed below 1 GB free, so that one LU's memory is reused by the
/// next. Process-wide: the CLI's main calls it, and the Python module at its import. No-op
/// without glibc.
void keep_large_blocks_in_heap();

}  // namespace whirl
