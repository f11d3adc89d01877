#include "io/run_control.hpp"

#include <atomic>
#include <mutex>

namespace crushlab {
namespace {
std::atomic<bool> g_stop{false};
std::mutex g_mutex;  // guards the hook and the folder
std::function<void(const ProgressEvent&)> g_hook;
std::string g_committed;
}  // namespace

void request_stop() { g_stop = true; }
void clear_stop() { g_stop = false; }
bool stop_requested() { return g_stop.load(std::memory_order_relaxed); }

void stop_if_requested(const std::string& where) {
  if (stop_requested()) throw Interrupted{where};
}

void set_progress_hook(std::function<void(const ProgressEvent&)> hook) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_hook = std::move(hook);
}

void report_progress(const ProgressEvent& e) {
  std::function<void(const ProgressEvent&)> hook;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    hook = g_hook;
  }
  if (hook) hook(e);
}

void note_committed_folder(const std::string& dir) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_committed = dir;
}

std::string last_committed_folder() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_committed;
}

}  // namespace crushlab
