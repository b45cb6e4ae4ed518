// Running a sweep (sweep/sweep_file.h) in-process through porescale's scene and run entry points,
// `jobs` points at once (one std::thread each) with `threads` engine threads per point, then
// building its tables (sweep/sweep_tables.h).
//
// DIR layout:
//   DIR/manifest.json   the sweep (its text and path), porelab version, commit, start date and
//                       every point: index, dir, values (as written), replicate, seed, scene_text,
//                       scene_sha256, status (pending | running | completed | failed |
//                       interrupted), message, wall_s, rank (the MPI rank that ran it, 0 without
//                       MPI); resumed (dates), extended (date, points kept, the earlier sweep's
//                       text); rewritten atomically on every change
//   DIR/points/NNNN/    the point's porescale run (summary.json, run.h5, series.csv, ...)
//   DIR/tables.h5       every table (groups tables/<name>), DIR/<name>.csv one file per table
// DIR is claimed with porelab::OutputDir (a second sweep into it is refused).  A DIR holding the
// manifest of the same sweep (same point hashes, in order) is resumed: a point whose manifest
// status is completed and whose summary.json says completed, with the run.h5 scene text hashing
// to the point's hash, is kept; every other point is run again (its directory overwritten).  A
// DIR holding the manifest of an edited sweep (an axis value or replicate added, points in
// another order) whose points include every completed point of the manifest (by scene hash) is
// extended: those points are kept, moved to their new index (points/NNNN), the manifest's
// `extended` lists when and the earlier sweep text, and only the new points run.  A DIR holding
// another sweep's manifest (one that would drop a completed point, or none completed), or points/
// without a manifest, is refused unless `overwrite` (which removes the earlier points, tables and
// manifest; other files stay).
// Ctrl-C (SIGINT/SIGTERM; one porelab::InterruptGuard for the sweep): no new point starts, the
// running points stop after their current step with status interrupted, no tables are written;
// rerunning resumes.  A point that throws (unstable, a stage that never equilibrates) is failed
// with its message; the tables are built from the others.
// MPI (`mpirun -n R upscale run ...`, DIR on a file system every rank sees): rank 0 claims DIR,
// keeps the manifest and builds the tables; points go to whichever slot (jobs per rank, R ranks)
// is free, so the tables are the serial ones.  Under mpirun, Ctrl-C ends every rank (OpenMPI
// sends SIGTERM); the manifest then holds the finished points and a rerun resumes.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "sweep/mpi_ranks.h"
#include "sweep/scene_run.h"
#include "sweep/sweep_file.h"

namespace upscale::sweep {

struct RunnerOptions {
  std::filesystem::path out;
  int jobs = 1;       // points at once
  int threads = 0;    // engine threads per point (0: the scene's [run] threads, else cores / jobs);
                      // the packing a scene builds uses this (or cores / jobs) too
  bool overwrite = false;
  bool progress = false;  // a progress line on stderr
  double checkpoint_interval_s = kCheckpointInterval_s;  // a point's checkpoints, in wall time (a kill loses at most this of each)
  const MpiRanks* mpi = nullptr;  // the ranks of an mpirun job (null or one rank: this process alone)
};

struct SweepOutcome {
  size_t points = 0, completed = 0, kept = 0;  // kept: completed by an earlier invocation
  std::vector<std::string> failed;       // "point 0003 (values): message"
  bool interrupted = false;
  std::vector<std::string> tables;       // names of the tables written
  std::vector<std::string> table_errors; // tables that could not be built, and why
};

class SweepRunner {
 public:
  SweepRunner(Sweep sweep, RunnerOptions options);
  // Claims DIR, runs the points, writes the tables.  Throws porelab::Error when DIR cannot be
  // used (another sweep's outputs, in use, unwritable).
  // Rank 0 of an mpirun job (or the only process) does all of the above and hands points to
  // the other ranks; on any other rank run() serves rank 0 (runs the points it is given, `jobs`
  // at once, into the shared DIR) until told to stop, and returns an empty outcome.
  SweepOutcome run();

 private:
  SweepOutcome run_rank();
  Sweep sweep_;
  RunnerOptions options_;
};

}  // namespace upscale::sweep
