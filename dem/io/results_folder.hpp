// Results folders are written atomically: everything goes into a temporary sibling folder
// "<dir>.partial-<pid>", which is moved into place only when complete — every file in it
// flushed to disk — (replacing an existing folder only when the caller allowed it). On any
// exception the temporary folder, and any parent folder created for it, are removed, so no
// half-written results are ever left; leftovers of killed runs (".partial-<pid>" of a process
// that no longer exists) are removed when the next run stages the same folder.
// Output errors (a file in the way, no write permission, disk full) are OutputError (exit 1)
// naming the path. Also the progress-line time format.
#pragma once
#include <exception>
#include <functional>
#include <string>
#include <vector>

namespace crushlab {

// The folder `dir` names, written so that its last component is the folder's own name: trailing
// separators and "." / ".." resolved ("results/x/" -> "results/x", "." -> the absolute current
// folder), so that "<dir>.partial-<pid>" and "<dir>.checkpoint" lie beside it, never inside it.
std::string results_folder_path(const std::string& dir);
// "<dir>.checkpoint" of results_folder_path(dir): where a restartable command keeps its state.
std::string checkpoint_folder_path(const std::string& dir);
// A folder crushlab wrote: it holds the marker file kResultsMarker (every StagedFolder writes
// it), or a summary.json naming crushlab (folders written before the marker).
inline constexpr const char* kResultsMarker = ".crushlab-results";
bool is_results_folder(const std::string& dir);
// What a results folder holds that crushlab did not write into it (relative paths, folders with a
// trailing '/'): the entries its marker does not list, looked for inside the results folders
// crushlab wrote within it (an oedometer test's report/) too. Empty for a folder whose marker
// lists nothing (written before 2026-12-25: it cannot be told).
std::vector<std::string> entries_not_written_by_crushlab(const std::string& dir);
// Every input file a command reads is noted here (the readers of io do it: case files, grain and
// packing files, HDF5 and JSON results, tests.csv), so that a results folder never replaces one:
// check_results_folder refuses a folder that holds a noted input (before the run and again just
// before the results are moved into place, when every input has been read).
void note_input_file(const std::string& path);
// Before an input file is opened: throws CaseError "<path>: is a folder, not <a_kind>" or "...: is
// not a regular file (a device or a pipe?), not <a_kind>" (a_kind: "a case file", "an HDF5 file";
// a FIFO would block the open, /dev/zero never end). A missing file is left to the reader.
void refuse_non_regular_input(const std::string& path, const std::string& a_kind);
// Before any long computation (and again before the results are moved into place): throws
// CaseError if `dir` is the filesystem root, the current folder or one of its ancestors; if it
// exists and !overwrite; or if it exists and is not a crushlab results folder (--overwrite
// replaces only what crushlab wrote: never a folder of the user's, its inputs, or /); or if it
// holds an input of this run (note_input_file), or is a symbolic link to nothing.
void check_results_folder(const std::string& dir, bool overwrite);
// Before a computation: `dir` is not empty, not a file, and can be created where it is to go
// (its nearest existing ancestor is a writable directory; a probe folder is created and
// removed there). Throws OutputError naming what is wrong. Writes nothing.
void check_output_location(const std::string& dir, const std::string& what = "output folder");

// The temporary folder of one results folder: created by the constructor (after
// check_results_folder and check_output_location), filled by the caller, moved into place by
// commit(); removed by the destructor if commit() was not reached. (For several processes, as
// under MPI, one creates it and passes path() to the others.)
class StagedFolder {
 public:
  StagedFolder(std::string dir, bool overwrite);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  const std::string& path() const { return tmp_; }
  void commit();

 private:
  std::string dir_, tmp_;
  bool overwrite_, committed_ = false;
  std::vector<std::string> created_parents_;  // deepest last
};

// fill(tmp) writes the files into tmp; then tmp is renamed to dir.
void write_results_folder(const std::string& dir, bool overwrite, const std::function<void(const std::string&)>& fill);

// Writes `text` to `path` and checks every step (open, write, flush, close): OutputError.
void write_text_file(const std::string& path, const std::string& text);
// Flushes a file's data to disk (fsync); OutputError on failure.
void sync_file(const std::string& path);
// Removes "<path>.partial-<pid>" / "<path>.tmp-<pid>" siblings left by processes that no
// longer exist; returns how many were removed.
int remove_stale_partials(const std::string& path);

// The checkpoint folder `ck` of an earlier run writing `dir`, before anything runs (one policy
// for every restartable command):
//  * results complete (dir/summary.json) and a checkpoint left: killed between the results'
//    rename and the checkpoint's removal; the checkpoint is stale and removed;
//  * overwrite without resume: start afresh, the checkpoint is removed;
//  * a checkpoint with its case.toml but without a file of `required`, or with nothing but its
//    case.toml (the run was stopped before its first checkpoint: nothing to resume) is removed
//    with a note, and the run starts afresh;
//  * neither: refused (an interrupted run is not silently discarded or continued);
//  * resume: continued if ck holds case.toml equal to `case_text` and every file of `required`;
//    otherwise refused (with overwrite: removed, start afresh). Keys listed in `may_change`
//    (dotted paths, e.g. "sedimentation.max_time": limits, not physics) may differ: the run then
//    continues under the new case text, which replaces ck/case.toml, with a note naming them.
// Returns true when the run is to be resumed from ck. `what` names the run in messages.
bool settle_checkpoint_folder(const std::string& ck, const std::string& dir, const std::string& case_text,
                              const std::string& case_file, bool overwrite, bool resume,
                              const std::vector<std::string>& required, const std::string& what,
                              const std::vector<std::string>& may_change = {});

// Whether a checkpoint started from the case text `started_with` may be continued by a run of
// `case_text`: the same text, or the same but for the keys of `may_change` (settle_checkpoint_folder's
// rule; the study runner checks every variant with it before the first one starts).
bool resumable_with(const std::string& started_with, const std::string& case_text, const std::vector<std::string>& may_change);

// Whether two case texts are the same case: they parse to the same TOML (they may differ in comments
// and layout, the header line naming the overrides included). The study runner keeps a finished
// variant by this rule.
bool same_case(const std::string& a, const std::string& b);

// A new checkpoint folder ck holding case.toml (the run's case text); when that cannot be written
// (a full disk) ck is removed again and the OutputError passed on: no empty case.toml is left.
void create_checkpoint_folder(const std::string& ck, const std::string& case_text);

// While alive, a checkpoint folder that an exception leaves without `state` (a run that failed
// before its first checkpoint: nothing to resume) is removed, so that the next run is not told
// to --resume it.
class StatelessCheckpointGuard {
 public:
  StatelessCheckpointGuard(std::string ck, std::string state) : ck_(std::move(ck)), state_(std::move(state)) {}
  ~StatelessCheckpointGuard();
  StatelessCheckpointGuard(const StatelessCheckpointGuard&) = delete;
  StatelessCheckpointGuard& operator=(const StatelessCheckpointGuard&) = delete;

 private:
  std::string ck_, state_;
  int exceptions_ = std::uncaught_exceptions();
};

// "42 s", "3.5 min", "1.2 h"
std::string format_duration(double seconds);

}  // namespace crushlab
