// Durable file writes for run folders, checkpoints and outputs (DESIGN §5, §8): write to a
// temporary name, fsync, rename, fsync the folder, so a crash, a signal or a full disk leaves
// either the old file or the new one, never a half-written one. Failures are IoErrors that name
// the file and the system's reason (e.g. "No space left on device").
#pragma once

#include <string>

namespace areq {

// Writes `bytes` to `path` (created or truncated) and fsyncs it. On failure the partial file is
// removed and an IoError is thrown.
void write_file_synced(const std::string& path, const std::string& bytes);
// Replaces `path` atomically: write_file_synced(path + ".tmp"), rename, fsync of the folder.
void write_file_atomically(const std::string& path, const std::string& bytes);
// fsync of an existing file or folder (IoError on failure).
void fsync_path(const std::string& path);
// rename(from, to) followed by an fsync of to's folder (IoError on failure).
void rename_durably(const std::string& from, const std::string& to);
// The whole file; an IoError naming it when it cannot be read.
std::string read_file(const std::string& path);
// Whether `path` is a regular file; false, never a throw, for a name the file system refuses
// (e.g. one longer than NAME_MAX), so that the caller's "cannot open" error names it.
bool is_existing_file(const std::string& path);
// An IoError for `what` on `path` with strerror(errno_value).
[[noreturn]] void throw_io_error(const std::string& what, const std::string& path, int errno_value);

}  // namespace areq
