// The one wrapper of the MPI C library (OpenMPI through CMake's find_package(MPI)): the ranks of
// `mpirun -n R upscale run ...`, and tagged text messages between them.
//
// MPI is initialised only when the process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE,
// PMIX_RANK or PMI_SIZE in the environment), so a plain `upscale run` never touches MPI.  Thread
// level MPI_THREAD_FUNNELED: every call comes from the thread that constructed MpiRanks.  A build
// without MPI (PORELAB_HAVE_MPI undefined) has one rank; started by a launcher with more than one
// rank it throws porelab::Error, so R copies never race for the same output directory.
#pragma once
#include <optional>
#include <string>

namespace upscale::sweep {

class MpiRanks {
 public:
  MpiRanks(int* argc, char*** argv);
  ~MpiRanks();
  MpiRanks(const MpiRanks&) = delete;
  MpiRanks& operator=(const MpiRanks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ranks of this job on this node (OMPI_COMM_WORLD_LOCAL_SIZE; `size` when the launcher does not say).
  int local_size() const { return local_size_; }

  struct Message {
    int source = 0, tag = 0;
    std::string text;
  };
  void send(int dest, int tag, const std::string& text) const;
  // A message that has arrived from any rank with any tag, or nothing (does not wait).
  std::optional<Message> poll() const;
  // Ends every rank of the job with exit status `code` (an error on one rank must not leave the
  // others waiting for it).
  [[noreturn]] void abort(int code) const;

 private:
  bool initialised_ = false;
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

}  // namespace upscale::sweep
