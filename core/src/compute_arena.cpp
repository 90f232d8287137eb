#include <hrad/core/compute_arena.h>

#include <map>
#include <mutex>

namespace hrad {

tbb::task_arena& computeArena(int threads) {
    const int n = threads > 0 ? threads : tbb::task_arena::automatic;
    static std::mutex mutex;
    // Never destroyed: an arena must not outlive TBB's own state at exit.
    static auto* arenas = new std::map<int, tbb::task_arena>();
    const std::lock_guard<std::mutex> lock(mutex);
    auto it = arenas->find(n);
    if (it == arenas->end())
        it = arenas->try_emplace(n, n, 1, tbb::task_arena::priority::high).first;
    return it->second;
}

}  // namespace hrad
