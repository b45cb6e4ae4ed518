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

// Process-wide allocator settings for the engine's allocation pattern; an executable's main calls
// it first (a library sets nothing process-wide by itself).
// Every neighbour rebuild of the DEM engine allocates the new pair list (a few MB) and frees the old one.  glibc
// serves blocks above 128 kB-32 MB with mmap and returns them with munmap, so each rebuild
// re-faults its pages and, with two threads, every munmap interrupts the other CPU to flush its
// TLB (in a VM, an exit per flush): measured on the 10k-sphere settling benchmark, the serial part
// of the 91 rebuilds took 1.0 s with two threads and 0.29 s with one, against 0.08 / 0.07 s with
// the blocks kept in the heap.  So blocks up to 32 MB come from the heap, and the heap is not
// trimmed below 1 GB of free top.
void tune_allocator();

}  // namespace porelab
