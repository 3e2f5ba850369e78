// panorelight — files: atomic output (write to a temporary name, rename on commit), removal
// of temporaries on SIGINT/SIGTERM, reading whole files. A failed or interrupted run leaves
// no half-written file that make would take for done (DESIGN.md).
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace pano {

// A temporary path "<dir>/.<name>.tmp.<pid>" next to `final_path`. commit() renames it over
// the final path; the destructor removes it if not committed. Registered for signal cleanup.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& tmp_path() const { return tmp_; }
  const std::string& final_path() const { return final_; }
  void commit();  // throws Error IO on failure

 private:
  std::string final_, tmp_;
  bool committed_ = false;
  int slot_hint_ = -1;
};

// Installs SIGINT/SIGTERM handlers that unlink every live AtomicFile temporary, then
// re-raise the signal. Called once by each tool.
void install_signal_cleanup();

// `dir`/`name` as std::filesystem joins them (an absolute `name` replaces `dir`): the one
// path join of the library.
std::string path_join(const std::string& dir, const std::string& name);

// Writes `bytes` to `path` atomically.
void write_file_atomic(const std::string& path, std::string_view bytes);
// Copies `from` to `to` atomically (a temporary renamed into place). A missing `from` is
// Error IO "no such file (<why>)" naming it; a failed copy is Error IO naming `to`.
void copy_file_atomic(const std::string& from, const std::string& to, const std::string& why);
// The same as a hard link when both lie on one file system (large files carried unchanged from
// stage to stage: every writer here replaces a file by rename, never in place, so a link is a
// copy), else a copy.
void link_or_copy_atomic(const std::string& from, const std::string& to, const std::string& why);
// Reads a whole file; throws Error IO (missing/unreadable) naming the file.
std::string read_file(const std::string& path);
// Creates a directory (and parents); throws Error IO when impossible (e.g. unwritable).
void make_dirs(const std::string& dir);
// Removes AtomicFile temporaries "<dir>/.<name>.tmp.<pid>" whose process no longer exists
// (left by a kill -9); a missing folder is fine. Not recursive; returns the number removed.
int remove_stale_temporaries(const std::string& dir);
// Checks `dir` is writable by creating and removing a probe file; throws Error IO.
void check_writable_dir(const std::string& dir);

}  // namespace pano
