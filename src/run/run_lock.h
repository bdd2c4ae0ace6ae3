// The lock of a run folder (DESIGN §8): `train` holds RUN/train.lock (flock, exclusive) for as
// long as it runs, so a second `train --resume` of the same folder fails at once, naming the
// process that holds it. The kernel drops the lock when its process dies, however it dies, so a
// stale lock file of a killed run is simply taken over. Plain C++ (POSIX).
#pragma once

#include <string>

namespace areq {

class RunLock {
 public:
  // Takes RUN_DIR/train.lock, writing "pid host" into it; a ConfigError naming the holder when
  // another process has it.
  explicit RunLock(const std::string& run_dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  static std::string file_name() { return "train.lock"; }

 private:
  int fd_ = -1;
};

}  // namespace areq
