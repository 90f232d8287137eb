// The task arena that hrad's parallel loops run in.
#pragma once

#include <tbb/task_arena.h>

namespace hrad {

/// The process-wide task arena of `threads` threads (<= 0: TBB's
/// automatic), of high priority, created on first use and kept until the
/// process ends. Every stage that runs in an arena of its own count runs in
/// this one: oneTBB keeps a worker for up to about a second in the arena it
/// last worked in (the caller's implicit arena after Embree's BVH build, or
/// an earlier stage's arena) before lending it to a new arena of the same
/// priority, and the Cornell box's first refinement pass and half of its
/// second ran on one thread of two for it. In one arena of higher priority
/// than the implicit ones the workers come at once.
tbb::task_arena& computeArena(int threads);

}  // namespace hrad
