// Running a built program from a test: fork + execv (no shell), stdout and stderr to files in a
// scratch directory, OMP_NUM_THREADS=1, optional extra environment and a file-size limit
// (RLIMIT_FSIZE with SIGXFSZ ignored, so writes beyond it fail with EFBIG as on a full disk),
// a wall-clock limit after which the child is killed, a kill after a set time or as soon as a
// condition holds (fault injection), and the outcome: exit status or signal.
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace porelab_test {

struct SpawnOptions {
  int timeout_s = 60;
  long file_size_limit = -1;                               // bytes; -1: none
  std::vector<std::pair<std::string, std::string>> env;    // set in the child
  double kill_after_s = -1;                                // SIGKILL after this long (fault injection); -1: never
  std::function<bool()> kill_when;                         // SIGKILL as soon as this holds (polled every 0.1 s)
};

struct Outcome {
  bool exited = false, timed_out = false, killed = false;
  int code = -1, signal = 0;
  std::string out, err;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline Outcome spawn(const std::vector<std::string>& argv, const std::filesystem::path& dir, const SpawnOptions& o = {}) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, 1);
    dup2(fe, 2);
    setenv("OMP_NUM_THREADS", "1", 1);
    for (const auto& [k, v] : o.env) setenv(k.c_str(), v.c_str(), 1);
    if (o.file_size_limit >= 0) {
      signal(SIGXFSZ, SIG_IGN);
      const rlimit r{static_cast<rlim_t>(o.file_size_limit), static_cast<rlim_t>(o.file_size_limit)};
      setrlimit(RLIMIT_FSIZE, &r);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  Outcome r;
  int status = 0;
  const auto start = std::chrono::steady_clock::now();
  double polled = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bool kill_now = o.kill_after_s >= 0 && el >= o.kill_after_s;
    if (o.kill_when && el >= polled + 0.1) {
      polled = el;
      kill_now = kill_now || o.kill_when();
    }
    if (kill_now) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.killed = true;
      break;
    }
    if (el > o.timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.exited = WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace porelab_test
