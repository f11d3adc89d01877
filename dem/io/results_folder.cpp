#include "io/results_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "io/case_error.hpp"
#include "io/run_control.hpp"

namespace crushlab {
namespace fs = std::filesystem;

std::string results_folder_path(const std::string& dir) {
  auto own_name = [](fs::path p) {  // "a/b/" -> "a/b"
    while (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
    return p;
  };
  fs::path p = own_name(fs::path(dir).lexically_normal());
  const std::string f = p.filename().string();
  if (p.empty() || f == "." || f == "..") {
    std::error_code ec;
    p = own_name(fs::absolute(p.empty() ? fs::path(".") : p, ec).lexically_normal());
  }
  return p.string();
}

std::string checkpoint_folder_path(const std::string& dir) { return results_folder_path(dir) + ".checkpoint"; }

bool is_results_folder(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / kResultsMarker, ec)) return true;
  std::ifstream f(fs::path(dir) / "summary.json");
  std::string head(4096, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(f.gcount()));
  return head.find("\"crushlab") != std::string::npos;
}

namespace {

std::vector<fs::path>& noted_inputs() {
  static std::vector<fs::path> v;
  return v;
}

// `inner` lies in (or is) `outer`: both canonical.
bool lies_in(const fs::path& inner, const fs::path& outer) {
  return std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end()).first == outer.end();
}

// The filesystem root, the current folder and its ancestors are never results folders.
void check_not_enclosing(const std::string& dir) {
  const std::string d = results_folder_path(dir);
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(fs::absolute(d, ec), ec);
  if (ec) throw CaseError(dir + ": cannot be a results folder: " + ec.message());
  if (target.empty() || !target.has_relative_path())
    throw CaseError(dir + ": the filesystem root cannot be a results folder; choose a new folder for the results");
  const fs::path here = fs::weakly_canonical(fs::current_path(ec), ec);
  if (!here.empty() && lies_in(here, target))
    throw CaseError(dir + ": is the current folder" + std::string(here == target ? "" : " or one of its ancestors") +
                    ", which cannot be a results folder; choose a new folder for the results");
}

// The marker of a results folder: a line saying what it is, then every entry crushlab wrote into
// it (relative paths, folders with a trailing '/', sorted), so that --overwrite can tell the
// user's files from crushlab's.
constexpr const char* kMarkerHead = "a results folder written by crushlab: --overwrite may replace it\n";
constexpr const char* kManifestHead = "written:\n";

std::string marker_text(const fs::path& folder) {
  std::vector<std::string> entries;
  for (const auto& e : fs::recursive_directory_iterator(folder)) {
    std::string rel = e.path().lexically_relative(folder).generic_string();
    if (rel == kResultsMarker) continue;
    if (e.is_directory() && !e.is_symlink()) rel += "/";
    entries.push_back(rel);
  }
  std::sort(entries.begin(), entries.end());
  std::string text = std::string(kMarkerHead) + kManifestHead;
  for (const std::string& r : entries) text += r + "\n";
  return text;
}

}  // namespace

std::vector<std::string> entries_not_written_by_crushlab(const std::string& dir) {
  std::ifstream f(fs::path(dir) / kResultsMarker);
  std::string line;
  bool listed = false;
  std::set<std::string> written;
  while (std::getline(f, line)) {
    if (listed) written.insert(line);
    listed = listed || line + "\n" == kManifestHead;
  }
  std::vector<std::string> foreign;
  if (!listed) return foreign;  // a marker of a build before 2026-12-25 lists nothing: cannot tell
  std::error_code ec;
  const fs::path root(dir);
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const bool folder = it->is_directory(ec) && !it->is_symlink(ec);
    const std::string rel = it->path().lexically_relative(root).generic_string();
    if (rel == kResultsMarker || written.count(folder ? rel + "/" : rel)) continue;
    if (folder && is_results_folder(it->path().string())) {  // a results folder crushlab wrote inside (a report)
      for (const std::string& r : entries_not_written_by_crushlab(it->path().string())) foreign.push_back(rel + "/" + r);
    } else {
      foreign.push_back(folder ? rel + "/" : rel);
    }
    if (folder) it.disable_recursion_pending();
  }
  return foreign;
}

void note_input_file(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (!ec && !p.empty()) noted_inputs().push_back(p);
}

void refuse_non_regular_input(const std::string& path, const std::string& a_kind) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw CaseError(path + ": is a folder, not " + a_kind);
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw CaseError(path + ": is not a regular file (a device or a pipe?), not " + a_kind);
}

void check_results_folder(const std::string& dir, bool overwrite) {
  check_not_enclosing(dir);
  const std::string d = results_folder_path(dir);
  std::error_code ec;
  if (fs::is_symlink(d, ec) && !fs::exists(d, ec))
    throw CaseError(dir + ": is a symbolic link to nothing (" + fs::read_symlink(d, ec).string() + "); choose another output folder");
  const fs::path target = fs::weakly_canonical(fs::absolute(d, ec), ec);
  for (const fs::path& in : noted_inputs())
    if (!target.empty() && lies_in(in, target))
      throw CaseError(dir + ": holds " + in.string() + ", an input of this run: the results would replace it; choose another output folder");
  if (!fs::exists(d, ec)) return;
  if (!fs::is_directory(d, ec)) throw CaseError(dir + ": exists and is not a folder; choose another output folder");
  if (!overwrite)
    throw CaseError(dir + ": results folder exists already; pass --overwrite to replace it, or choose another output folder");
  if (!is_results_folder(d))
    throw CaseError(dir + ": exists and is not a crushlab results folder (it holds no " + kResultsMarker +
                    " or crushlab summary.json); --overwrite replaces only a folder crushlab wrote: move it away or "
                    "choose another output folder");
  const std::vector<std::string> foreign = entries_not_written_by_crushlab(d);
  if (!foreign.empty()) {
    std::string list;
    for (std::size_t i = 0; i < foreign.size() && i < 3; ++i) list += (i ? ", " : "") + foreign[i];
    if (foreign.size() > 3) list += " and " + std::to_string(foreign.size() - 3) + " more";
    throw CaseError(dir + ": holds " + list + ", which crushlab did not write there; --overwrite replaces only what crushlab "
                    "wrote: move " + (foreign.size() == 1 ? "it" : "them") + " away first, or choose another output folder");
  }
}

void check_output_location(const std::string& dir, const std::string& what) {
  if (dir.empty()) throw OutputError(what + ": the path is empty");
  std::error_code ec;
  const fs::path target = fs::absolute(dir, ec);
  if (ec) throw OutputError(dir + ": " + what + ": " + ec.message());
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw OutputError(dir + ": " + what + " exists and is not a folder");
  // nearest existing ancestor
  fs::path a = target.parent_path();
  while (!a.empty() && !fs::exists(a, ec)) a = a.parent_path();
  if (a.empty()) a = "/";
  if (!fs::is_directory(a, ec))
    throw OutputError(dir + ": " + what + " cannot be created: " + a.string() + " is a file, not a folder");
  if (::access(a.c_str(), W_OK | X_OK) != 0)
    throw OutputError(dir + ": " + what + " cannot be created: no write permission in " + a.string());
  // a probe: creating a folder there must work (read-only mounts, full inode tables, ...)
  std::string probe = (a / (".crushlab-probe-XXXXXX")).string();
  std::vector<char> buf(probe.begin(), probe.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    throw OutputError(dir + ": " + what + " cannot be created in " + a.string() + ": " + std::strerror(errno));
  ::rmdir(buf.data());
}

int remove_stale_partials(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  const fs::path parent = p.parent_path();
  if (ec || !fs::is_directory(parent, ec)) return 0;
  const std::string base = p.filename().string();
  int removed = 0;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    for (const char* tag : {".partial-", ".tmp-"}) {
      const std::string prefix = base + tag;
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string pid_text = name.substr(prefix.size());
      char* end = nullptr;
      const long pid = std::strtol(pid_text.c_str(), &end, 10);
      if (pid_text.empty() || *end != '\0' || pid <= 0) continue;
      if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive
      fs::remove_all(e.path(), ec);
      if (!ec) {
        ++removed;
        std::fprintf(stderr, "note: removed %s, left by an interrupted run (process %ld)\n", e.path().c_str(), pid);
      }
    }
  }
  return removed;
}

StagedFolder::StagedFolder(std::string dir, bool overwrite) : dir_(results_folder_path(dir)), overwrite_(overwrite) {
  check_results_folder(dir_, overwrite_);
  check_output_location(dir_, "results folder");
  std::error_code ec;
  for (fs::path a = fs::absolute(dir_).parent_path(); !a.empty() && !fs::exists(a, ec); a = a.parent_path())
    created_parents_.insert(created_parents_.begin(), a.string());
  try {
    if (!created_parents_.empty()) fs::create_directories(created_parents_.back());
    remove_stale_partials(dir_);
    tmp_ = dir_ + ".partial-" + std::to_string(::getpid());
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
    write_text_file(tmp_ + "/" + kResultsMarker, kMarkerHead);
  } catch (const std::exception& e) {
    std::error_code ec2;  // the constructor failed: the destructor will not run
    if (!tmp_.empty()) fs::remove_all(tmp_, ec2);
    for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it) fs::remove(*it, ec2);
    if (const auto* f = dynamic_cast<const fs::filesystem_error*>(&e))
      throw OutputError(dir_ + ": cannot create the results folder: " + f->code().message());
    throw;
  }
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it) fs::remove(*it, ec);  // only if empty
}

void StagedFolder::commit() {
  check_results_folder(dir_, overwrite_);
  try {
    write_text_file(tmp_ + "/" + kResultsMarker, marker_text(tmp_));  // with the list of what it holds
    for (const auto& e : fs::recursive_directory_iterator(tmp_))
      if (e.is_regular_file()) sync_file(e.path().string());
    if (fs::exists(dir_)) fs::remove_all(dir_);  // only reached with overwrite
    fs::rename(tmp_, dir_);
  } catch (const fs::filesystem_error& e) {
    throw OutputError(dir_ + ": cannot move the results into place: " + e.code().message());
  }
  committed_ = true;
  note_committed_folder(dir_);
}

void write_results_folder(const std::string& dir, bool overwrite, const std::function<void(const std::string&)>& fill) {
  StagedFolder staged(dir, overwrite);
  fill(staged.path());
  staged.commit();
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw OutputError(path + ": cannot create file");
  f << text;
  f.flush();
  f.close();
  if (!f) {
    std::error_code ec;
    fs::remove(path, ec);  // no empty or cut file is left for a reader to take as complete
    throw OutputError(path + ": write failed (disk full?)");
  }
}

void create_checkpoint_folder(const std::string& ck, const std::string& case_text) {
  std::error_code ec;
  fs::create_directories(ck, ec);
  if (ec) throw OutputError(ck + ": cannot create the checkpoint folder: " + ec.message());
  try {
    write_text_file(ck + "/case.toml", case_text);
  } catch (...) {
    fs::remove_all(ck, ec);  // this run created it: a folder without its case is not left behind
    throw;
  }
}

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw OutputError(path + ": cannot open to flush: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw OutputError(path + ": flush to disk failed: " + std::strerror(err));
}

namespace {

// The two case texts agree but for the keys `may_change` (dotted paths); the keys that differ are
// appended to `changed`. False when either text is not TOML.
bool same_but(const std::string& a, const std::string& b, const std::vector<std::string>& may_change,
              std::vector<std::string>& changed) {
  try {
    toml::table ta = toml::parse(a), tb = toml::parse(b);
    for (const std::string& key : may_change) {
      const toml::node* na = ta.at_path(key).node();
      const toml::node* nb = tb.at_path(key).node();
      auto text = [](const toml::node* n) {
        std::ostringstream o;
        if (n) o << toml::node_view<const toml::node>(n);
        return o.str();
      };
      const bool differ = (na == nullptr) != (nb == nullptr) || text(na) != text(nb);
      if (differ) changed.push_back(key);
      for (toml::table* t : {&ta, &tb}) {
        const auto dot = key.rfind('.');
        toml::table* parent = dot == std::string::npos ? t : t->at_path(key.substr(0, dot)).as_table();
        if (parent) parent->erase(dot == std::string::npos ? key : key.substr(dot + 1));
        if (parent && parent != t && parent->empty()) t->erase(key.substr(0, dot));  // a table that held only the limit
      }
    }
    return ta == tb;
  } catch (const toml::parse_error&) {
    return false;
  }
}

}  // namespace

bool same_case(const std::string& a, const std::string& b) {
  std::vector<std::string> changed;
  return a == b || same_but(a, b, {}, changed);
}

bool resumable_with(const std::string& started_with, const std::string& case_text, const std::vector<std::string>& may_change) {
  std::vector<std::string> changed;
  return started_with == case_text || (!may_change.empty() && same_but(started_with, case_text, may_change, changed));
}

bool settle_checkpoint_folder(const std::string& ck, const std::string& dir, const std::string& case_text,
                              const std::string& case_file, bool overwrite, bool resume,
                              const std::vector<std::string>& required, const std::string& what,
                              const std::vector<std::string>& may_change) {
  check_not_enclosing(dir);  // before anything is removed
  if (!fs::exists(ck)) {
    if (resume) std::fprintf(stderr, "note: --resume: %s does not exist, nothing to resume; starting %s afresh\n", ck.c_str(), what.c_str());
    return false;
  }
  if (!fs::is_directory(ck))
    throw CaseError(ck + ": is not a folder (a file of yours?), where this run keeps its checkpoint; move it away or choose "
                         "another output folder");
  auto discard = [&](const std::string& why) {
    fs::remove_all(ck);
    std::fprintf(stderr, "note: %s: %s; removed it\n", ck.c_str(), why.c_str());
    return false;
  };
  std::string started_with;
  const bool has_case = fs::exists(ck + "/case.toml");
  if (has_case) {
    std::ifstream f(ck + "/case.toml");
    started_with.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  if (fs::exists(dir + "/summary.json") && (!has_case || resumable_with(started_with, case_text, may_change)))
    return discard("left by a run that completed its results folder " + dir);
  if (overwrite && !resume) return discard("--overwrite starts " + what + " afresh");
  if (has_case) {  // stopped before its first checkpoint: no state, no work in it to keep
    for (const std::string& f : required)
      if (!fs::exists(ck + "/" + f)) return discard("it holds no " + f + " (the run stopped before its first checkpoint): nothing to resume, starting afresh");
    bool only_case = true;
    for (const auto& e : fs::directory_iterator(ck)) only_case = only_case && e.path().filename() == "case.toml";
    if (only_case) return discard("it holds only the case file (the run stopped before any work was saved): nothing to resume, starting afresh");
  }
  if (!resume)
    throw CaseError(ck + ": an interrupted run of " + what + " left its state here; pass --resume to continue it, "
                         "or --overwrite to start afresh");
  std::string missing = has_case ? "" : "case.toml";
  for (const std::string& f : required)
    if (missing.empty() && !fs::exists(ck + "/" + f)) missing = f;
  if (!missing.empty()) {
    if (overwrite) return discard("it holds no " + missing + " (cut off while it was being created), cannot be resumed");
    throw CaseError(ck + ": holds no " + missing + " (cut off while it was being created), so it cannot be resumed; pass --overwrite to start afresh");
  }
  if (started_with != case_text && resumable_with(started_with, case_text, may_change)) {
    std::vector<std::string> changed;  // for the note
    same_but(started_with, case_text, may_change, changed);
    std::string list;
    for (const std::string& k : changed) list += (list.empty() ? "" : ", ") + k;
    std::fprintf(stderr, "note: %s: resuming with %s changed in %s (limits, not physics)\n", ck.c_str(),
                 list.empty() ? "only comments or layout" : list.c_str(), case_file.c_str());
    write_text_file(ck + "/case.toml", case_text);
    return true;
  }
  if (started_with != case_text) {
    std::string allowed;
    for (const std::string& k : may_change) allowed += (allowed.empty() ? "" : ", ") + k;
    if (overwrite) return discard("it was started from a different case text than " + case_file);
    throw CaseError(ck + ": was started from a different case text than " + case_file +
                    (allowed.empty() ? std::string() : " (only " + allowed + " may change on --resume)") +
                    "; pass --overwrite to start afresh");
  }
  return true;
}

StatelessCheckpointGuard::~StatelessCheckpointGuard() {
  if (std::uncaught_exceptions() <= exceptions_) return;
  std::error_code ec;
  if (!fs::exists(fs::path(ck_) / state_, ec)) fs::remove_all(ck_, ec);
}

std::string format_duration(double s) {
  char b[32];
  if (s < 120) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200) std::snprintf(b, sizeof b, "%.1f min", s / 60);
  else std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}

}  // namespace crushlab
