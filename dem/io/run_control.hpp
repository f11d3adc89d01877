// Run control of an in-process run (the Python package, issue 32): a cooperative stop and a
// progress hook. The CLI never requests a stop and installs no hook, so for it nothing changes;
// a killed CLI run resumes from its checkpoint, and a stopped in-process run does the same.
//
//  * request_stop() (Python's KeyboardInterrupt) asks the run to end at its next safe point:
//    right after a checkpoint file has been written (write_checkpoint_file: oedometer, scene),
//    between two tests of a crushing series and at every record sample of a running test (its
//    partial result is dropped; the finished tests are checkpointed), or in the study's queue
//    (its variants are stopped like a killed CLI run). The run then throws Interrupted, which is
//    not a std::exception, so that no catch of a protocol mistakes it for a failed computation;
//    the checkpoint stays, and the same call with resume continues the run.
//  * set_progress_hook(f): f is called with each progress event (a finished test, a checkpoint,
//    a finished study variant), from the thread that reached it. One run at a time per process.
#pragma once
#include <functional>
#include <string>

namespace crushlab {

struct Interrupted {
  std::string where;  // what the run had just done when it stopped
};

void request_stop();
void clear_stop();
bool stop_requested();
// Throws Interrupted{where} if a stop was requested.
void stop_if_requested(const std::string& where);

struct ProgressEvent {
  std::string kind;        // "test" (crushing series), "checkpoint", "variant" (study)
  long done = 0, total = 0;  // 0 when not known
  std::string text;        // the progress line as the CLI prints it, or the checkpoint file
  double elapsed_s = 0, eta_s = -1;  // eta < 0: not known
};
void set_progress_hook(std::function<void(const ProgressEvent&)> hook);  // nullptr: none
void report_progress(const ProgressEvent& e);  // calls the hook, if any

// The last results folder moved into place (StagedFolder::commit): what an in-process run wrote.
void note_committed_folder(const std::string& dir);
std::string last_committed_folder();

}  // namespace crushlab
