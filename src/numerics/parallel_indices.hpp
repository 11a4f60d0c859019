#pragma once
/// @file
/// The worker pool of every parallel loop (the speed sweeps, the uncertainty studies): work(i)
/// for every index on a few threads, each completion handed back to the calling thread.

#include <cstddef>
#include <functional>

namespace stallflutter {

/// The workers for `runs` independent runs: `threads` (0: std::thread::hardware_concurrency(),
/// 1 if unknown), never more than the runs, at least 1.
int worker_count(int threads, std::size_t runs);

/// Calls work(i) once for every i in [0, count) on `workers` threads (>= 1; 1: all on the
/// calling thread, in order), the workers taking the next index as they finish, and
/// completed(i) on the calling thread after each work(i) has returned, in the order they
/// finish. work must touch only what belongs to index i. An exception from work stops the
/// loop (the runs under way finish, no new one starts) and is rethrown here once the workers
/// are joined; one from completed likewise. `stop`, if given and it returns true (checked on
/// the calling thread after each completion), ends the loop without an exception: no new run
/// starts, and the runs under way finish and are handed to completed.
void for_each_index_in_parallel(std::size_t count, int workers, const std::function<void(std::size_t)>& work,
                                const std::function<void(std::size_t)>& completed,
                                const std::function<bool()>& stop = {});

}  // namespace stallflutter
