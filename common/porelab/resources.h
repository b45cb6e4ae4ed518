// What a run may take of the machine: an estimate of the memory a model needs is checked against
// the memory available to this process before anything is allocated, so that a scene asking for
// 10^10 spheres is refused with the estimate instead of ending in std::bad_alloc or the OOM killer.
// Available memory is the smaller of /proc/meminfo's MemAvailable and the cgroup (v2 or v1) limit
// less its current use; the environment variable PORELAB_MEMORY_LIMIT (bytes, or a string with a
// unit such as "2 GiB") lowers it further.
#pragma once
#include <string>

namespace porelab {

// Bytes this process may still allocate (an estimate; +inf when nothing is known).
double available_memory_bytes();

// Throws Error "<what> needs about <X> GiB of memory (<detail>); <Y> GiB are available" when
// `bytes` exceeds 80% of available_memory_bytes().
void require_memory(double bytes, const std::string& what, const std::string& detail = "");

// Throws Error "<what> '<path>' is <X> MiB; <what>s are limited to <Y> MiB" when the file is larger
// than `limit_bytes` (a missing file passes: its reader reports it).  Returns the size.
double require_file_size(const std::string& path, double limit_bytes, const std::string& what);

// Working memory of one particle with its neighbour-list entries, pair histories (about ten pairs)
// and output buffers, and of one bond: the figures require_memory is called with.
inline constexpr double kBytesPerParticle = 1200.0;
inline constexpr double kBytesPerBond = 240.0;

}  // namespace porelab
