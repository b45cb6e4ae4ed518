#include "sweep/mpi_ranks.h"

#include <fmt/format.h>

#include <cstdlib>
#include <string>

#include "porelab/types.h"

#ifdef PORELAB_HAVE_MPI
#include <mpi.h>
#endif

namespace upscale::sweep {

namespace {

// The world size an MPI launcher announces in the environment (0: not started by one).
int launcher_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return std::getenv("PMIX_RANK") ? 1 : 0;
}

#ifdef PORELAB_HAVE_MPI
void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int n = 0;
  MPI_Error_string(rc, text, &n);
  throw porelab::Error(fmt::format("MPI: {} failed: {}", what, std::string(text, static_cast<size_t>(n))));
}
#endif

}  // namespace

MpiRanks::MpiRanks(int* argc, char*** argv) {
  const int announced = launcher_size();
  if (announced == 0) return;
#ifdef PORELAB_HAVE_MPI
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  initialised_ = true;
  if (provided < MPI_THREAD_FUNNELED) throw porelab::Error("MPI: the library does not provide MPI_THREAD_FUNNELED");
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  local_size_ = size_;
  if (const char* v = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) local_size_ = std::max(1, std::atoi(v));
#else
  (void)argc;
  (void)argv;
  if (announced > 1)
    throw porelab::Error(fmt::format("started by an MPI launcher with {} ranks, but this build has no MPI (configure found no "
                                     "MPI; install libopenmpi-dev and rebuild, or run without mpirun and use --jobs)",
                                     announced));
#endif
}

MpiRanks::~MpiRanks() {
#ifdef PORELAB_HAVE_MPI
  if (initialised_) MPI_Finalize();
#endif
}

void MpiRanks::send(int dest, int tag, const std::string& text) const {
#ifdef PORELAB_HAVE_MPI
  check(MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD), "MPI_Send");
#else
  (void)dest;
  (void)tag;
  (void)text;
  throw porelab::Error("MPI: send without MPI");
#endif
}

std::optional<MpiRanks::Message> MpiRanks::poll() const {
#ifdef PORELAB_HAVE_MPI
  if (!initialised_) return std::nullopt;
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return std::nullopt;
  int count = 0;
  check(MPI_Get_count(&st, MPI_CHAR, &count), "MPI_Get_count");
  Message m;
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.text.resize(static_cast<size_t>(count));
  check(MPI_Recv(m.text.data(), count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  return m;
#else
  return std::nullopt;
#endif
}

void MpiRanks::abort(int code) const {
#ifdef PORELAB_HAVE_MPI
  if (initialised_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace upscale::sweep
