#pragma once
// Checkpoint writes that fail cleanly (src/io/checkpoint_guard.cpp).
#include <string>

#include "pardem/io/checkpoint.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io {

// Collective: throws Error(kExitWrite) on every rank if rank 0 finds less than `need` bytes free
// in the file system of `path`.
void check_space(const Comm& comm, const std::string& path, double need);

// Collective, after a write that failed on every rank with `what` (`err`: this rank's errno):
// removes `tmp` and throws Error(kExitWrite) with the reason and the free space.
[[noreturn]] void write_failed(const Comm& comm, const std::string& path, const std::string& tmp,
                               const std::string& what, int err);

}  // namespace pardem::io
