#include "study.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "crush/crush_case.hpp"
#include "crush/single_grain_crush.hpp"
#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_reader.hpp"
#include "io/json_writer.hpp"
#include "io/mpi_ranks.hpp"
#include "io/results_folder.hpp"
#include "io/run_control.hpp"
#include "io/svg_plot.hpp"
#include "oedometer/oedometer_case.hpp"
#include "setup/provenance.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {
// ---------------------------------------------------------------- protocols a study runs

// The protocols a study runs: the commands of the registry with headline numbers (commands.hpp).
using StudyProtocol = Command;
std::vector<const StudyProtocol*> study_protocols() {
  std::vector<const StudyProtocol*> out;
  for (const Command& c : commands())
    if (!c.headlines.empty()) out.push_back(&c);
  return out;
}

}  // namespace

const KeySchema& study_keys() {
  static const KeySchema schema = [] {
    std::vector<KeyDoc> keys = {
        {"name", "string", "file stem", kFolderNameRule, "study name; default output folder results/studies/<name>"},
        {"base", "string", "required", "a crush or oedometer case", "the base case (relative to the study file)"},
        {"protocol", "string", "the base's kind", "\"crush\", \"oedometer\"", "the kind of case the base must be"},
        {"output", "string", "results/studies/<name>", "not empty", "study folder (relative to the current folder; --output overrides)"},
        {"set", "table", "{}", "case keys", "overrides of every variant (a variant's own win): { \"series.tests\" = 24 }"},
        {"variant[].label", "string", "required", "unique, printable, at most 200 bytes", "the variant's name (its results folder variants/<label>)"},
        {"variant[].set", "table", "{}", "case keys", "overrides: { \"bond.tensile_strength\" = 930e6 } or nested tables"},
        {"sweep.mode", "string", "\"factorial\"", "\"factorial\", \"zip\"", "every combination of the value lists, or their i-th values together"},
        {"sweep.values", "table", "required", "case keys = non-empty arrays; at most 10000 variants in a study", "the swept keys and their values: { \"bond_variation.cov\" = [0.1, 0.25] }"},
    };
    // reference values: report = { m = 3.78, sigma0_MPa = 21.42, source = "Table 9" } per
    // [[variant]], and [[sweep.report]] tables, one per sweep variant in sweep order
    for (const char* at : {"variant[].report.", "sweep.report[]."}) {
      keys.push_back({std::string(at) + "source", "string", "\"\"", "", "where the reference values come from (\"Table 9\")"});
      for (const StudyProtocol* p : study_protocols())
        for (const std::string& h : p->headlines)
          keys.push_back({at + h, "number", "none", "finite", "reference " + h + " (" + p->name + ")"});
    }
    return KeySchema("study", keys);
  }();
  return schema;
}

bool is_study_table(const toml::table& t) { return t.contains("base"); }

std::string case_kind(const std::string& file) {
  const toml::table t = parse_case_file(file);
  if (is_study_table(t)) return "study";
  auto has = [&](const char* k) { return t.contains(k); };
  if (has("simulation")) return "scene";
  if (has("specimen") || has("test")) return "calibration";
  if (has("box") || t["grain"].is_array()) return "oedometer";
  if (has("dem")) return "bridge";
  if (has("mesh") || has("load")) return "fem";
  if (has("compression") || has("series")) return "crush";
  if (has("grain")) return "generation";
  if (has("variant") || has("sweep"))
    throw CaseError(file + ": not a study file: it has " + (has("variant") ? "[[variant]]" : "[sweep]") +
                    " but names no base case (a study needs base = \"<case.toml>\", the case its variants change)");
  throw CaseError(file + ": cannot tell what kind of case this is: a scene case has [simulation]; a grain [grain] and "
                  "[output]; a crushing series [grain], [compression] and [series]; an oedometer [box] and [[grain]]; "
                  "a calibration [specimen] and [test]; a bridge [dem]; a FEM case [mesh] or [load] "
                  "(crushlab keys <kind> lists the keys of each)");
}

namespace {

double member(const JsonValue& j, const std::string& key, double scale = 1) {
  return j.has(key) && j[key].kind == JsonValue::Kind::kNumber ? j[key].number * scale : NAN;
}

// Headline numbers of a finished variant, in the order of its protocol's headlines.
// s: the variant's summary.json.
std::vector<double> read_headlines(const StudyProtocol& p, const JsonValue& s, const std::string& dir) {
  if (p.name == "crush") {
    const JsonValue none;
    const JsonValue& w = s.has("weibull") ? s["weibull"] : none;
    return {member(s, "valid"), member(w, "m"), member(w, "sigma0_Pa", 1e-6), member(w, "sigma_mean_Pa", 1e-6)};
  }
  double k0 = NAN;
  if (fs::exists(dir + "/report/summary.json")) {
    const JsonValue r = read_json_file(dir + "/report/summary.json");
    if (r.has("lateral_stresses")) k0 = member(r["lateral_stresses"], "K0");
  }
  return {member(s, "h0_m", 1e3), member(s, "initial_core_void_ratio"), k0, member(s, "final_sigma_z_Pa", 1e-6),
          member(s, "final_void_ratio")};
}

// ---------------------------------------------------------------- the study file
struct Variant {
  std::string label, folder;  // folder: the label as a file name
  CaseOverrides set;
  std::map<std::string, double> reference;
  std::string source;         // of the reference values
  std::string at;             // "<study file>:<line>"
  std::string where;          // "<study file>:<line>: variant '<label>'"
  double sweep_x = NAN;       // the first swept key's value (plots)
};

struct Study {
  std::string file, text, name, base, output;
  const StudyProtocol* protocol = nullptr;
  std::string sweep_key;      // the first swept key (plots against it); empty without a sweep
  std::vector<Variant> variants;
};

std::string line_of(const std::string& file, const toml::node* n) {
  return n && n->source().begin.line > 0 ? file + ":" + std::to_string(n->source().begin.line) : file;
}

// A TOML value as the text --set takes (strings quoted: they read back as strings).
std::string toml_text(const toml::node& n) {
  if (n.is_floating_point()) {  // the shortest text that reads back as the same float: 4.65e+08, 0.1, 2.0
    const double v = *n.value<double>();
    std::string t = exact_number(v);
    if (std::isfinite(v) && t.find_first_of(".e") == std::string::npos) t += ".0";
    if (!std::isfinite(v)) t = v != v ? "nan" : v > 0 ? "inf" : "-inf";
    return t;
  }
  std::ostringstream s;
  n.visit([&](const auto& v) { s << v; });
  return s.str();
}

// {a = {b = 1}, "c.d" = 2} -> ("a.b", 1), ("c.d", 2)
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix + std::string(k.str());
    if (const toml::table* sub = v.as_table()) flatten(*sub, key + ".", out);
    else out.push_back({key, &v});
  }
}

std::string folder_name(const std::string& label) {
  std::string f;
  for (unsigned char ch : label) f += std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.' || ch == '=' ? char(ch) : '_';
  if (f.find_first_not_of('.') == std::string::npos) f = std::string(f.size(), '_');  // not "." or ".."
  return f;
}

// The names crushlab gives to files and folders beside a variant's results folder
// variants/<folder>: a label whose folder name looks like one of them would collide with (or be
// removed as) another variant's checkpoint, log or leftover temporary folder. "" if none.
bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

std::string reserved_suffix(const std::string& folder) {
  for (const char* end : {".checkpoint", ".log"})
    if (ends_with(folder, end)) return end;
  for (const char* mid : {".checkpoint.", ".partial-", ".tmp-"})
    if (folder.find(mid) != std::string::npos) return mid;
  return "";
}

// The overrides of a `set` table (flattened to dotted keys).
CaseOverrides read_set(CheckedTable& t) {
  CaseOverrides out;
  const toml::node* set = t.raw("set");
  if (!set) return out;
  if (!set->is_table()) t.fail("set", "expected a table of overrides: set = { \"bond.tensile_strength\" = 930e6 }");
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(*set->as_table(), "", leaves);
  for (const auto& [k, n] : leaves) out.push_back({k, toml_text(*n)});
  return out;
}

// The study's common overrides first, those of the variant replacing any of the same key.
CaseOverrides with_common(const CaseOverrides& common, const CaseOverrides& own) {
  CaseOverrides out;
  for (const CaseOverride& c : common) {
    bool replaced = false;
    for (const CaseOverride& o : own) replaced = replaced || o.key == c.key;
    if (!replaced) out.push_back(c);
  }
  out.insert(out.end(), own.begin(), own.end());
  return out;
}

void read_reference(CheckedTable& r, const StudyProtocol& p, Variant& v) {
  v.source = r.string("source", "");
  for (const std::string& h : p.headlines)
    if (r.has(h)) v.reference[h] = r.number(h, {-1e300, 1e300, false, false});
  r.finish();
}

// A study's variants are each a run of hours: more than this many is a mistake of the sweep (20
// values of 8 keys, factorial, are 2.56e10 variants: read one by one, they would fill the memory).
constexpr std::size_t kMaxVariants = 10000;
// A variant's folder name (its label) and the suffixes crushlab adds (<label>.checkpoint.partial-<pid>,
// <label>.report.log) stay within the file system's 255 bytes per name.
constexpr std::size_t kMaxLabelBytes = kFolderNameMaxBytes;

std::string article(const std::string& kind) { return (kind == "oedometer" ? "an " : "a ") + kind; }

Study read_study(const std::string& file, const std::string& output_option) {
  Study s;
  s.file = file;
  toml::table root = parse_case_file(file, &s.text);
  if (!is_study_table(root)) throw CaseError(file + ": not a study file (a study names its base case: base = \"<case.toml>\")");
  CheckedTable top(root, file, "", &study_keys());
  s.name = top.string("name", fs::path(file).stem().string());
  check_folder_name(top, "name", s.name);
  fs::path base = top.string("base");
  if (base.empty()) top.fail("base", "expected a non-empty path to the base case (base = \"<case.toml>\")");
  if (base.is_relative()) base = fs::path(file).parent_path() / base;
  s.base = base.lexically_normal().string();
  s.output = top.string("output", "results/studies/" + s.name);
  if (s.output.empty()) top.fail("output", "expected a non-empty folder");
  if (!output_option.empty()) s.output = output_option;
  std::string kind;  // the base case's kind, from its tables (as crushlab check tells it)
  try {
    kind = case_kind(s.base);
  } catch (const CaseError& e) {
    top.fail("base", e.what());
  }
  std::string names;
  for (const StudyProtocol* p : study_protocols()) names += (names.empty() ? "\"" : ", \"") + p->name + "\"";
  const bool runnable = kind == "crush" || kind == "oedometer";
  const std::string want = top.string("protocol", runnable ? kind : "crush", {"crush", "oedometer"});
  for (const StudyProtocol* p : study_protocols())
    if (p->name == want) s.protocol = p;
  if (kind != want)
    top.fail("base", s.base + " is " + article(kind) + " case, not " + article(want) + " case (a study runs " + names + " cases)");

  const CaseOverrides common = read_set(top);
  for (CheckedTable& vt : top.array_of_tables("variant")) {
    Variant v;
    v.label = vt.string("label");
    if (v.label.empty()) vt.fail("label", "expected a non-empty label");
    v.at = line_of(file, vt.raw("label"));
    v.where = v.at + ": variant '" + v.label + "'";
    v.set = with_common(common, read_set(vt));
    if (auto r = vt.table("report")) read_reference(*r, *s.protocol, v);
    vt.finish();
    s.variants.push_back(v);
    if (s.variants.size() > kMaxVariants)
      throw CaseError(v.at + ": variant '" + v.label + "': more than " + std::to_string(kMaxVariants) +
                      " variants (allowed: at most " + std::to_string(kMaxVariants) + " variants in a study)");
  }

  if (auto sw = top.table("sweep")) {
    const bool zip = sw->string("mode", "factorial", {"factorial", "zip"}) == "zip";
    const toml::node* values = sw->raw("values");
    if (!values) sw->fail("", "missing required key 'sweep.values' (a table of key = [values])");
    if (!values->is_table()) sw->fail("values", "expected a table of key = [values]: values = { \"bond_variation.cov\" = [0.1, 0.25] }");
    std::vector<std::pair<std::string, const toml::node*>> keys;
    flatten(*values->as_table(), "", keys);
    if (keys.empty()) sw->fail("values", "the sweep names no key (expected key = [values])");
    std::size_t count = zip ? 0 : 1;
    for (const auto& [k, n] : keys) {
      const toml::array* a = n->as_array();
      if (!a)
        throw CaseError(line_of(file, n) + ": sweep.values." + k + ": expected an array of values, e.g. [" + toml_text(*n) +
                        "] (one value is a [[variant]] with set = { ... })");
      if (a->empty())
        throw CaseError(line_of(file, n) + ": sweep.values." + k + ": expected a non-empty array of values (an empty sweep runs nothing)");
      if (zip && count && a->size() != count)
        throw CaseError(line_of(file, n) + ": sweep.values." + k + ": " + std::to_string(a->size()) +
                        " values, but the zipped lists before have " + std::to_string(count) + " (mode = \"zip\" needs equal lengths)");
      if (!zip && count > kMaxVariants / a->size())  // (checked before multiplying: no overflow)
        throw CaseError(line_of(file, n) + ": sweep.values: the factorial sweep has more than " + std::to_string(kMaxVariants) +
                        " variants (allowed: at most " + std::to_string(kMaxVariants) + " variants in a study)");
      count = zip ? a->size() : count * a->size();
    }
    if (s.variants.size() + count > kMaxVariants)
      throw CaseError(line_of(file, values) + ": sweep.values: " + std::to_string(s.variants.size()) + " variants and " +
                      std::to_string(count) + " sweep variants (allowed: at most " + std::to_string(kMaxVariants) +
                      " variants in a study)");
    s.sweep_key = keys[0].first;
    std::vector<CheckedTable> reports = sw->array_of_tables("report");
    if (!reports.empty() && reports.size() != count)
      sw->fail("report", std::to_string(reports.size()) + " reference tables for " + std::to_string(count) + " sweep variants (one per variant, in sweep order)");
    for (std::size_t i = 0; i < count; ++i) {
      Variant v;
      std::size_t rest = i;
      for (std::size_t k = keys.size(); k-- > 0;) {  // the last key varies fastest
        const toml::array& a = *keys[k].second->as_array();
        const std::size_t j = zip ? i : rest % a.size();
        rest = zip ? rest : rest / a.size();
        v.set.insert(v.set.begin(), {keys[k].first, toml_text(*a.get(j))});
        if (k == 0) v.sweep_x = a.get(j)->value<double>().value_or(NAN);
      }
      for (const CaseOverride& o : v.set) {
        std::string shown = o.value;
        if (shown.size() > 1 && (shown.front() == '"' || shown.front() == '\'')) shown = shown.substr(1, shown.size() - 2);
        v.label += (v.label.empty() ? "" : ",") + o.key + "=" + shown;
      }
      v.at = line_of(file, keys[0].second);
      v.where = v.at + ": sweep variant '" + v.label + "'";
      if (!reports.empty()) read_reference(reports[i], *s.protocol, v);
      v.set = with_common(common, v.set);
      s.variants.push_back(v);
    }
    sw->finish();
  }
  top.finish();
  if (s.variants.empty()) top.fail("", "the study has no variants (give [[variant]] tables or a [sweep])");
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    Variant& v = s.variants[i];
    v.folder = folder_name(v.label);
    if (!printable_utf8(v.label))
      throw CaseError(v.at + ": variant label with control characters or invalid UTF-8 (allowed: printable UTF-8; the "
                             "label is printed and written into study.md, study.csv and summary.json)");
    if (v.folder.size() > kMaxLabelBytes)
      throw CaseError(v.at + ": variant '" + utf8_prefix(v.label, 40) + "...': the label has " +
                      std::to_string(v.label.size()) + " bytes (allowed: at most " + std::to_string(kMaxLabelBytes) +
                      ", it names the variant's results folder)");
    if (const std::string suffix = reserved_suffix(v.folder); !suffix.empty())
      throw CaseError(v.where + ": the label's folder name '" + v.folder + "' ends in or holds '" + suffix +
                      "', which crushlab puts beside a results folder (<folder>.checkpoint, <folder>.log, "
                      "<folder>.report.log, <folder>.partial-<pid>, <folder>.tmp-<pid>): choose another label");
    for (std::size_t j = 0; j < i; ++j)
      if (s.variants[j].label == v.label || s.variants[j].folder == v.folder)
        throw CaseError(v.where + ": the label is given twice (first at " + s.variants[j].where +
                        "); every variant needs its own label (its results folder)");
  }
  return s;
}

// ---------------------------------------------------------------- validation and cost
// Particle-steps of one variant, and the measured one-thread rate used to turn them into time.
struct Cost {
  double particle_steps = NAN, rate = NAN;  // rate: particle-steps per second on one thread
  std::string from;                         // the committed run the estimate scales
};

std::string repo_root(const std::string& self) {
  for (fs::path p = fs::path(self).parent_path(); !p.empty() && p != p.parent_path(); p = p.parent_path())
    if (fs::exists(p / "docs/crush_runs") && fs::exists(p / "cases")) return p.string();
  return "";
}

// Committed runs (docs/<folder>/*/summary.json) of a protocol.
std::vector<std::pair<std::string, JsonValue>> committed_runs(const std::string& root, const std::string& folder) {
  std::vector<std::pair<std::string, JsonValue>> out;
  std::error_code ec;
  if (root.empty() || !fs::is_directory(root + "/" + folder, ec)) return out;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root + "/" + folder)) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& d : dirs)
    if (fs::exists(d / "summary.json")) {
      try {
        out.push_back({d.lexically_relative(root).string(), read_json_file((d / "summary.json").string())});
      } catch (const CaseError&) {
      }
    }
  return out;
}

std::string canonical_path(const std::string& root, const std::string& a) {
  std::error_code ec;
  const fs::path p = fs::path(a).is_relative() ? fs::path(root) / a : fs::path(a);
  return fs::weakly_canonical(p, ec).string();
}

// The text of a file ("" if it cannot be read).
std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream t;
  t << in.rdbuf();
  return in ? t.str() : "";
}

// Crushing series: particle-steps ~ tests x micrograins x simulated compression time (max strain
// x D / platen velocity), per simulated second as in the committed run that resembles the variant
// most. In order: a run that names its build (its rate is today's kernels'; runs before issue 26's
// provenance are slower per particle-step), the same number of micrograins (grain files were
// regenerated under the same names), the same case text as run (its case.toml; a case file edited
// since — e.g. its time step — makes the old run's steps per simulated second wrong), then the
// nearest grain diameter; scaled by the ratio of the two compression steps at release
// (release_time_step: a stiffer variant takes smaller steps).
Cost crush_cost(const CrushCase& c, const std::string& root) {
  Cost k;
  const std::string case_text = file_text(c.file);
  const double dt = release_time_step(c.test, c.seed, c.file);  // the variant's compression step at release
  std::array<double, 4> best{1e300, 1e300, 1e300, 1e300};
  for (const auto& [dir, s] : committed_runs(root, "docs/crush_runs")) {
    if (!s.has("performance") || !s.has("case_file") || !s.has("grain_diameter_m")) continue;
    const std::string run_case = file_text(root + "/" + dir + "/case.toml");
    const std::array<double, 4> d{s.has("build") ? 0.0 : 1.0,
                                  member(s, "micrograins") == double(c.test.grain.centres.size()) ? 0.0 : 1.0,
                                  !run_case.empty() && run_case == case_text ? 0.0 : 1.0,
                                  std::fabs(member(s, "grain_diameter_m") - c.test.grain_diameter)};
    if (!(d < best)) continue;
    try {
      const CrushCase ref = read_crush_case(canonical_path(root, s["case_file"].str()));
      const JsonValue& perf = s["performance"];
      const double t_ref = ref.test.max_strain * ref.test.grain_diameter / ref.test.platen_velocity;
      const double per = member(perf, "particle_steps") / (member(s, "tests") * member(s, "micrograins") * t_ref);
      const double t = c.test.max_strain * c.test.grain_diameter / c.test.platen_velocity;
      // steps per simulated second follow the compression step at release (stiffer bonds, a
      // smaller step: the stiffness x4 variant costs ~2x)
      const double steps = release_time_step(ref.test, ref.seed, ref.file) / dt;
      k.particle_steps = per * steps * double(c.tests) * double(c.test.grain.centres.size()) * t;
      k.rate = member(perf, "particle_steps_per_s") / std::max(1.0, member(perf, "workers"));
      k.from = dir;
      best = d;
    } catch (const CaseError&) {
    }
  }
  return k;
}

// Oedometer: micrograins x steps. The steps are the case's own: sedimentation for the simulated time
// the committed run settled (capped by max_time) at the sedimentation step, then the load steps
// the platen needs to reach final_height_ratio x h0, each loading_time + rest_time, at the
// compression step (the fixed one, or the automatic step estimated on one grain of each kind,
// estimated_automatic_step). h0 is the committed run's h0 scaled by the solid heights V_s / A. The
// committed run is the one of the same case file, else the first; its rate (particle-steps per
// second and thread) turns the steps into time.
Cost oedometer_cost(const OedometerCase& c, const std::string& root) {
  Cost k;
  const double micro = specimen_micrograins(c);
  const OedometerStepPlan plan = plan_oedometer_steps(c);
  const double dt = c.time_step > 0 ? c.time_step : estimated_automatic_step(c);
  if (!(dt > 0 && std::isfinite(dt))) return k;
  for (const auto& [dir, s] : committed_runs(root, "docs/oedometer_runs")) {
    if (!s.has("performance") || !s.has("case_file") || !s.has("h0_m") || !s.has("sedimentation")) continue;
    const bool same = canonical_path(root, s["case_file"].str()) == canonical_path("", c.file);
    if (!k.from.empty() && !same) continue;
    double bulk = NAN;  // h0 / solid height of the committed run
    try {
      bulk = member(s, "h0_m") / plan_oedometer_steps(read_oedometer_case(canonical_path(root, s["case_file"].str()))).solid_height;
    } catch (const CaseError&) {
      continue;
    }
    if (!(bulk > 0 && std::isfinite(bulk))) continue;
    const double travel = (1 - c.final_height_ratio) * bulk * plan.solid_height;
    const double load_steps = std::min(double(c.max_load_steps), std::ceil(travel / (c.platen_velocity * c.loading_time)));
    const double settle = std::min(c.sedimentation_max_time, member(s["sedimentation"], "time_s"));
    k.particle_steps = micro * (settle / plan.sedimentation_step + load_steps * (c.loading_time + c.rest_time) / dt);
    const JsonValue& perf = s["performance"];
    k.rate = member(perf, "particle_steps_per_s") / std::max(1.0, member(perf, "threads"));
    k.from = dir;
    if (same) break;
  }
  return k;
}

// Reads every variant through its protocol's reader (errors name the study line and the
// variant); returns the cost estimates.
std::vector<Cost> validate(const Study& s, const std::string& root) {
  std::vector<Cost> costs;
  for (const Variant& v : s.variants) {
    try {
      if (s.protocol->name == "crush") costs.push_back(crush_cost(read_crush_case(s.base, v.set), root));
      else costs.push_back(oedometer_cost(read_oedometer_case(s.base, v.set), root));
    } catch (const CaseError& e) {
      throw CaseError(v.where + ": " + e.what());
    }
  }
  return costs;
}

int default_jobs(int jobs) { return jobs > 0 ? jobs : std::max(1u, std::thread::hardware_concurrency()); }

// ---------------------------------------------------------------- the study table
std::string number_text(double v) { return std::isfinite(v) ? exact_number(std::round(v * 1e4) / 1e4) : ""; }

struct Row {
  const Variant* v;
  std::string status;  // done, failed: <why>, not run
  std::vector<double> values;
  std::string build;  // the build that made the variant's results (its summary.json), "" if unknown
};

// The build a finished variant's summary.json `s` names (`git` of its "build"), "" when it names
// none: a study resumed with another build, or a variant copied in, has variants of several builds.
std::string variant_build(const JsonValue& s) {
  if (!s.has("build") || !s["build"].has("git") || s["build"]["git"].kind != JsonValue::Kind::kString) return "";
  return s["build"]["git"].string;
}

// The columns `names` of a records.csv that an oedometer test wrote (rows with every value finite).
std::vector<std::vector<double>> csv_columns(const std::string& path, const std::vector<std::string>& names) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<double>> out(names.size());
  if (!std::getline(in, line)) return out;
  std::vector<long> at(names.size(), -1);
  long col = 0;
  for (std::size_t b = 0; b <= line.size(); ++col) {
    const std::size_t e = std::min(line.find(',', b), line.size());
    for (std::size_t k = 0; k < names.size(); ++k)
      if (line.compare(b, e - b, names[k]) == 0) at[k] = col;
    b = e + 1;
  }
  for (long a : at)
    if (a < 0) return out;
  while (std::getline(in, line)) {
    std::vector<double> v;
    col = 0;
    for (std::size_t b = 0; b <= line.size(); ++col) {
      const std::size_t e = std::min(line.find(',', b), line.size());
      for (std::size_t k = 0; k < names.size(); ++k)
        if (at[k] == col) v.resize(names.size()), v[k] = std::strtod(line.substr(b, e - b).c_str(), nullptr);
      b = e + 1;
    }
    bool ok = v.size() == names.size();
    for (double x : v) ok = ok && std::isfinite(x);
    if (ok)
      for (std::size_t k = 0; k < names.size(); ++k) out[k].push_back(v[k]);
  }
  return out;
}

// All compression curves of an oedometer study on one e - lg sigma_z plot (report Fig. 41 style).
void write_compression_curves(const std::vector<Row>& rows, const std::string& dir) {
  SvgPlot p("compression curves", {"vertical stress σz [kPa]", true}, {"void ratio e [-]"});
  bool any = false;
  for (const Row& r : rows) {
    if (r.status != "done") continue;
    const auto c = csv_columns(dir + "/variants/" + r.v->folder + "/records.csv", {"sigma_z [Pa]", "void_ratio [-]"});
    std::vector<double> x, y;
    for (std::size_t i = 0; i < c[0].size(); ++i)
      if (c[0][i] > 0) x.push_back(c[0][i] * 1e-3), y.push_back(c[1][i]);
    if (x.size() < 2) continue;
    p.line(x, y, r.v->label);
    any = true;
  }
  if (any) p.write(dir + "/compression_curves.svg");
}

void write_tables(const Study& s, const std::vector<Row>& rows, const std::string& dir) {
  const std::vector<std::string>& h = s.protocol->headlines;
  // study.csv
  std::string csv = "label,overrides,status";
  for (const std::string& c : h) csv += "," + c + ",report_" + c + ",diff_" + c;
  csv += ",report_source\n";
  auto quoted = [](std::string t) {
    std::string q = "\"";
    for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  std::string md = "# Study " + s.name + "\n\nBase case `" + s.base + "` (" + s.protocol->name + "), " +
                   std::to_string(rows.size()) + " variants; study file `" + s.file + "`.\n\n| variant | overrides | status |";
  for (const std::string& c : h) md += " " + c + " | report | diff |";
  md += " source |\n|---|---|---|";
  for (std::size_t i = 0; i < h.size(); ++i) md += "---:|---:|---:|";
  md += "---|\n";
  JsonWriter j;
  j.begin_object().value("crushlab_version", build_info().version).value("study", s.name).value("study_file", s.file);
  write_build(j);
  j.value("base", s.base).value("protocol", s.protocol->name).begin_array("variants");
  for (const Row& r : rows) {
    std::string set;
    for (const CaseOverride& o : r.v->set) set += (set.empty() ? "" : " ") + o.key + "=" + o.value;
    csv += quoted(r.v->label) + "," + quoted(set) + "," + quoted(r.status);
    md += "| " + r.v->label + " | `" + (set.empty() ? "-" : set) + "` | " + r.status + " |";
    j.begin_object().value("label", r.v->label).value("overrides", override_list(r.v->set)).value("status", r.status);
    if (!r.build.empty()) j.value("build", r.build);
    j.value("folder", "variants/" + r.v->folder).begin_object("results");
    for (std::size_t c = 0; c < h.size(); ++c)
      if (std::isfinite(r.values[c])) j.value(h[c], r.values[c]);
    j.end_object().begin_object("report");
    for (const auto& [k, x] : r.v->reference) j.value(k, x);
    if (!r.v->source.empty()) j.value("source", r.v->source);
    j.end_object().begin_object("difference");
    for (std::size_t c = 0; c < h.size(); ++c) {
      const auto ref = r.v->reference.find(h[c]);
      const double x = ref == r.v->reference.end() ? NAN : ref->second, d = r.values[c] - x;
      csv += "," + number_text(r.values[c]) + "," + number_text(x) + "," + number_text(d);
      md += " " + number_text(r.values[c]) + " | " + number_text(x) + " | " + number_text(d) + " |";
      if (std::isfinite(d)) j.value(h[c], d);
    }
    j.end_object().end_object();
    csv += "," + quoted(r.v->source) + "\n";
    md += " " + r.v->source + " |\n";
  }
  j.end_array().end_object();
  std::string builds;
  for (const Row& r : rows)
    if (!r.build.empty()) builds += (builds.empty() ? "" : ", ") + r.v->label + " " + r.build;
  if (!builds.empty()) md += "\nBuilds that made the variants: " + builds + ".\n";
  write_text_file(dir + "/study.csv.tmp", csv);
  write_text_file(dir + "/study.md.tmp", md);
  write_text_file(dir + "/summary.json.tmp", j.str());
  for (const char* f : {"study.csv", "study.md", "summary.json"}) fs::rename(dir + "/" + f + ".tmp", dir + "/" + f);

  if (s.protocol->name == "oedometer") write_compression_curves(rows, dir);
  // the headline numbers against the first swept key, with the report's points
  if (s.sweep_key.empty()) return;
  for (std::size_t c = 0; c < h.size(); ++c) {
    std::vector<double> x, y, rx, ry;
    for (const Row& r : rows) {
      if (!std::isfinite(r.v->sweep_x)) continue;
      if (std::isfinite(r.values[c])) x.push_back(r.v->sweep_x), y.push_back(r.values[c]);
      if (auto f = r.v->reference.find(h[c]); f != r.v->reference.end()) rx.push_back(r.v->sweep_x), ry.push_back(f->second);
    }
    if (x.empty() && rx.empty()) continue;
    SvgPlot p(s.name + ": " + h[c] + " against " + s.sweep_key, {s.sweep_key}, {h[c]});
    if (!x.empty()) p.scatter(x, y, "crushlab", "#1f77b4");
    if (!rx.empty()) p.scatter(rx, ry, "report", "#d62728");
    p.write(dir + "/" + h[c] + ".svg");
  }
}

// ---------------------------------------------------------------- the queue
struct Child {
  std::size_t variant;
  int step;  // 0: the run, 1: its report (oedometer)
};

// The environment of a variant's process: this one's without the MPI launcher's variables, so
// that a study spread over ranks starts plain one-process runs (a child that found its parent's
// rank variables would try to join the parent's MPI job).
std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string v = *e;
    bool launcher = false;
    for (const char* p : {"OMPI_", "PMI_", "PMIX_", "SLURM_STEP_NUM_TASKS=", "MPI_LOCALNRANKS="})
      launcher = launcher || v.rfind(p, 0) == 0;
    if (!launcher) env.push_back(v);
  }
  return env;
}

// The next of `running` to end (its status in `status`); -1 when none is left. Only the study's
// own children are waited for (in the Python package other children of the process are not
// ours). A stop requested by an in-process run (io/run_control.hpp) ends the running variants
// with SIGTERM — as a killed CLI study: their checkpoints stay — and throws Interrupted.
pid_t wait_for_child(const std::map<pid_t, Child>& running, int& status) {
  while (!running.empty()) {
    for (const auto& [pid, c] : running) {
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid || (r < 0 && errno != EINTR)) return r < 0 ? -1 : r;
    }
    if (stop_requested()) {
      for (const auto& [pid, c] : running) kill(pid, SIGTERM);
      for (const auto& [pid, c] : running) waitpid(pid, &status, 0);
      throw Interrupted{"study: stopped; unfinished variants continue with resume"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

pid_t start_child(const std::vector<std::string>& args, const std::string& log) {
  const std::vector<std::string> env = child_environment();
  std::vector<char*> envp;
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("study: cannot start a child process (fork)");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);    // dies with the study
    if (getppid() != parent) _exit(127);  // the study died before prctl
    std::FILE* f = std::freopen(log.c_str(), "a", stdout);
    if (!f || dup2(fileno(stdout), 2) < 0) _exit(126);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  return pid;
}

std::string last_error(const std::string& log) {
  std::ifstream in(log);
  std::string line, err;
  while (std::getline(in, line))
    if (line.rfind("error: ", 0) == 0 || line.rfind("internal error: ", 0) == 0) err = line;
  return err.empty() ? "see " + log : err;
}

}  // namespace

void check_study(const std::string& file, const std::string& self, int jobs) {
  const Study s = read_study(file, "");
  const std::vector<Cost> costs = validate(s, repo_root(self));
  std::printf("%s: valid study %s — %zu %s variants of %s, output %s\n", file.c_str(), s.name.c_str(), s.variants.size(),
              s.protocol->name.c_str(), s.base.c_str(), s.output.c_str());
  const int n = std::max(1, std::min(default_jobs(jobs), static_cast<int>(s.variants.size())));
  double total_h = 0;
  std::vector<double> free_at(n, 0.0);  // the queue as the study runs it: the next variant on the first free job
  bool all = true;
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    const Cost& k = costs[i];
    const double h = k.particle_steps / k.rate / 3600;
    if (!std::isfinite(h)) {  // no committed run of the protocol found beside this binary
      all = false;
      std::printf("  %-40s cost not estimated (no committed run to scale)\n", s.variants[i].label.c_str());
      continue;
    }
    total_h += h;
    *std::min_element(free_at.begin(), free_at.end()) += h;
    std::printf("  %-40s %.3g particle-steps, %s on one thread (scaled from %s)\n", s.variants[i].label.c_str(),
                k.particle_steps, format_duration(h * 3600).c_str(), k.from.c_str());
  }
  const double wall_h = *std::max_element(free_at.begin(), free_at.end());
  std::printf("  total %s of one-thread runs%s: about %s with %d at a time\n", format_duration(total_h * 3600).c_str(),
              all ? "" : " (without the variants not estimated)", format_duration(wall_h * 3600).c_str(), n);
}

namespace {

// --overwrite of a study folder: what variants/ holds of variants this study does not have (the
// study it replaces: their results folders, checkpoints and logs, crushlab's) goes, so that the
// folder tells how it was made; the variants of this study are replaced by their own runs (with
// --overwrite alone their logs start afresh too). Anything else in variants/ (not crushlab's) stays.
void clear_variants(const std::string& variants, const Study& s, bool fresh_logs) {
  std::error_code ec;
  if (!fs::is_directory(variants, ec)) return;
  std::set<std::string> ours;
  for (const Variant& v : s.variants) ours.insert(v.folder);
  auto strip = [](const std::string& name, const std::string& end) {  // "" unless name is <owner><end>
    return name.size() > end.size() && ends_with(name, end) ? name.substr(0, name.size() - end.size()) : std::string();
  };
  std::vector<fs::path> gone;
  for (const auto& e : fs::directory_iterator(variants, ec)) {
    const std::string name = e.path().filename().string();
    const bool link = e.is_symlink(ec);
    std::string owner = strip(name, ".report.log");
    if (owner.empty()) owner = strip(name, ".log");
    const bool log = !owner.empty() && e.is_regular_file(ec) && !link;
    if (log) {
      if (!ours.count(owner) || fresh_logs) gone.push_back(e.path());
      continue;
    }
    owner = strip(name, ".checkpoint");
    if (!owner.empty()) {
      if (!ours.count(owner) && !link && fs::exists(e.path() / "case.toml", ec)) gone.push_back(e.path());
      continue;
    }
    if (!ours.count(name) && !link && e.is_directory(ec) && is_results_folder(e.path().string())) {
      check_results_folder(e.path().string(), true);  // refuses one that holds files of the user's
      gone.push_back(e.path());
    }
  }
  for (const fs::path& g : gone) fs::remove_all(g, ec);
}

// The case file a finished variant's results name ("" when they name none or cannot be read).
std::string recorded_case_file(const Hdf5Reader& record) {
  try {
    return record.attribute("/", "case_file");
  } catch (const std::exception&) {
    return "";
  }
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return !a.empty() && fs::equivalent(a, b, ec) && !ec;
}

// Before the first variant starts, every variant is checked, so that a study does not compute for
// hours and then fail on a later variant: a finished one (kept) must have been run with the case
// it would be run with now, the same TOML but for comments and layout (the base case or an override
// edited since is refused, not mixed into the table); an interrupted one must be resumable from its
// checkpoint; and every folder a variant will write must be a place its run may write
// (check_results_folder).
void check_variants_before_running(const Study& s, const std::string& dir, const StudyOptions& o) {
  const StudyProtocol& p = *s.protocol;
  for (const Variant& v : s.variants) {
    const std::string folder = dir + "/variants/" + v.folder, ck = checkpoint_folder_path(folder);
    std::string text;
    parse_case_file(s.base, &text, v.set);
    std::error_code ec;
    const bool finished = fs::exists(folder + "/summary.json", ec);
    if (finished && !o.overwrite) {
      std::string recorded;
      std::unique_ptr<Hdf5Reader> record;
      try {
        record = std::make_unique<Hdf5Reader>(folder + "/" + p.case_record);
        recorded = record->attribute("/", "crushlab_case");
      } catch (const CaseError& e) {
        throw CaseError(folder + ": variant '" + v.label + "' is finished, but its case text cannot be read (" + e.what() +
                        "), so it cannot be told whether it is this variant; pass --overwrite to run the study afresh");
      }
      if (recorded != text && same_case(recorded, text) && same_file(recorded_case_file(*record), s.base)) {
        // the same case (the same parsed TOML, of the same case file: the files it names resolve
        // alike): a comment, the layout or the header line naming the overrides differ (e.g. a
        // series run by hand with --set key=word, which the study writes 'word')
        std::fprintf(stderr, "note: %s: kept: its case text as run differs from the one this study gives now in comments or layout only\n",
                     folder.c_str());
        continue;
      }
      if (recorded != text)
        throw CaseError(folder + ": variant '" + v.label + "' was run with another case text than " + s.base +
                        " with its overrides gives now (the base case, or a file it names, changed since); restore it, or pass "
                        "--overwrite to run the study afresh");
      continue;
    }
    if (!o.overwrite && fs::exists(ck + "/case.toml", ec) &&
        !resumable_with(file_text(ck + "/case.toml"), text, p.resume_may_change))
      throw CaseError(ck + ": variant '" + v.label + "' was started from another case text than " + s.base +
                      " with its overrides gives now; restore it, or pass --overwrite to start the study afresh");
    if (fs::exists(folder, ec) || fs::is_symlink(folder, ec)) check_results_folder(folder, true);
  }
}

}  // namespace

// The study folder, checked and made ready: ours (its study.toml is this study's text: --resume),
// another study's (--overwrite), or new (it appears whole: its study.toml and variants/).
void prepare_study_folder(const Study& s, const std::string& file, const std::string& dir, const StudyOptions& o) {
  std::error_code ec;
  bool restated = false;  // its study.toml is this study's but for comments and layout: rewritten below
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw CaseError(dir + ": is a file, not a study folder");
    if (!fs::exists(dir + "/study.toml")) {
      if (!fs::is_empty(dir, ec))
        throw CaseError(dir + ": exists and holds no study (no study.toml): not a study folder of crushlab; choose another output");
    } else {
      if (!is_results_folder(dir))
        throw CaseError(dir + ": holds a study.toml but no " + std::string(kResultsMarker) +
                        ": not a study folder crushlab made; choose another output");
      const std::string theirs = file_text(dir + "/study.toml");
      // the same study but for comments and layout is this study (an edited comment must not cost a re-run)
      const bool ours = same_case(theirs, s.text);
      if (!ours && !o.overwrite)
        throw CaseError(dir + ": holds the results of another study (its study.toml differs from " + file +
                        "); choose another output, or --overwrite to replace them");
      restated = ours && theirs != s.text && !o.overwrite;
      if (ours && !o.resume && !o.overwrite)
        throw CaseError(dir + ": holds the results of this study; pass --resume to continue it (finished variants are kept), "
                              "or --overwrite to run every variant afresh");
    }
  }
  check_variants_before_running(s, dir, o);
  check_output_location(dir, "study folder");
  if (restated) {
    write_text_file(dir + "/study.toml", s.text);
    std::fprintf(stderr, "note: %s/study.toml: differed from %s in comments or layout only; rewritten with its text\n", dir.c_str(),
                 file.c_str());
  }
  if (fs::exists(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir);
  if (!fs::exists(dir, ec)) {
    StagedFolder staged(dir, false);
    write_text_file(staged.path() + "/study.toml", s.text);
    fs::create_directories(staged.path() + "/variants");
    staged.commit();
  } else {
    if (o.overwrite) clear_variants(dir + "/variants", s, !o.resume);
    write_text_file(dir + "/study.toml.tmp", s.text);
    fs::rename(dir + "/study.toml.tmp", dir + "/study.toml");
    fs::create_directories(dir + "/variants");
  }
}

void run_study(const std::string& file, const StudyOptions& o) {
  const Study s = read_study(file, o.output);
  validate(s, "");
  const std::string dir = results_folder_path(s.output);
  // Under mpirun / srun the variants are spread over the ranks (variant i on rank i % size): rank 0
  // makes the folder (its refusal is every rank's), each rank runs its share, rank 0 tabulates.
  const int rank = ranks::rank(), size = ranks::size();
  std::string refused;
  if (rank == 0) {
    try {
      prepare_study_folder(s, file, dir, o);
    } catch (const CaseError& e) {
      refused = e.what();
    }
  }
  refused = ranks::broadcast(refused);
  if (!refused.empty()) throw CaseError(refused);

  const StudyProtocol& p = *s.protocol;
  const int jobs = default_jobs(o.jobs);
  std::vector<Row> rows;
  for (const Variant& v : s.variants) rows.push_back({&v, "not run", std::vector<double>(p.headlines.size(), NAN), ""});
  auto folder = [&](std::size_t i) { return dir + "/variants/" + s.variants[i].folder; };
  auto finished = [&](std::size_t i, int step) {
    return step == 0 ? fs::exists(folder(i) + "/summary.json") : fs::exists(folder(i) + "/report/summary.json");
  };
  const int steps = p.name == "oedometer" ? 2 : 1;  // an oedometer test, then its report (K0)
  std::vector<std::pair<std::size_t, int>> queue;
  std::vector<int> queue_first;  // per variant: the step it starts from
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    int first = 0;
    while (first < steps && !o.overwrite && finished(i, first)) ++first;
    if (first < steps && static_cast<int>(i % static_cast<std::size_t>(size)) == rank) queue.push_back({i, first});
    queue_first.push_back(first);
  }
  const std::string who = size > 1 ? " (rank " + std::to_string(rank) + " of " + std::to_string(size) + ")" : "";
  if (o.progress)
    std::printf("study %s%s: %zu variants of %s (%zu to run, %d at a time) in %s\n", s.name.c_str(), who.c_str(),
                s.variants.size(), s.base.c_str(), queue.size(), jobs, dir.c_str());
  std::fflush(stdout);

  std::map<pid_t, Child> running;
  std::vector<std::chrono::steady_clock::time_point> started(s.variants.size());
  std::size_t next = 0, done = 0, failed = 0;
  const std::size_t to_run = queue.size();
  const auto t0 = std::chrono::steady_clock::now();
  while (next < queue.size() || !running.empty()) {
    while (next < queue.size() && static_cast<int>(running.size()) < jobs) {
      const auto [i, step] = queue[next++];
      std::vector<std::string> args{o.self};
      if (step == 0) {
        args.insert(args.end(), {p.name, s.base, "--output", folder(i), "--quiet", p.one_thread, "1"});
        for (const CaseOverride& c : s.variants[i].set) args.insert(args.end(), {"--set", c.key + "=" + c.value});
        // --overwrite alone: afresh; --resume (with --overwrite: what cannot be resumed starts afresh)
        if (o.overwrite) args.push_back("--overwrite");
        if (o.resume || !o.overwrite) args.push_back("--resume");
      } else {
        args.insert(args.end(), {"oedometer-report", folder(i)});
        if (o.overwrite) args.push_back("--overwrite");
      }
      if (step == queue_first[i]) started[i] = std::chrono::steady_clock::now();
      running[start_child(args, folder(i) + (step == 0 ? ".log" : ".report.log"))] = {i, step};
    }
    int status = 0;
    const pid_t pid = wait_for_child(running, status);
    if (pid < 0) break;
    const auto it = running.find(pid);
    const Child c = it->second;
    running.erase(it);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok && c.step + 1 < steps) {  // the report of an oedometer test: queued next
      queue.insert(queue.begin() + static_cast<long>(next), {c.variant, c.step + 1});
      continue;
    }
    ++done;
    const std::string log = folder(c.variant) + (c.step == 0 ? ".log" : ".report.log");
    if (WIFSIGNALED(status)) {  // a killed process writes no error line: the study writes it
      std::ofstream(log, std::ios::app) << "error: killed by signal " << WTERMSIG(status) << " (" << strsignal(WTERMSIG(status))
                                        << "); its checkpoint stays: the study's --resume continues it\n";
    }
    const std::string why = ok ? "" : last_error(log);
    failed += ok ? 0 : 1;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = el / double(done) * double(to_run - done);
    report_progress({"variant", static_cast<long>(done), static_cast<long>(to_run),
                     s.variants[c.variant].label + (ok ? ": done" : ": FAILED (" + why + ")"), el, eta});
    if (o.progress) {
      std::printf("  [%zu/%zu] %s: %s in %s; study ETA %s\n", done, to_run, s.variants[c.variant].label.c_str(),
                  ok ? "done" : ("FAILED (" + why + ")").c_str(),
                  format_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - started[c.variant]).count()).c_str(),
                  done == to_run ? "0 s" : format_duration(eta).c_str());
      std::fflush(stdout);
    }
    if (!ok) rows[c.variant].status = "failed: " + why;
  }
  // several ranks: every rank's share done (a collective), then rank 0 tabulates them all
  failed = static_cast<std::size_t>(ranks::sum_all(static_cast<double>(failed)));
  const std::size_t ran = static_cast<std::size_t>(ranks::sum_all(static_cast<double>(to_run)));
  if (rank > 0) return;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].status.rfind("failed", 0) == 0) continue;
    if (!finished(i, steps - 1)) {  // another rank's variant that failed
      if (fs::exists(folder(i) + ".log")) rows[i].status = "failed: " + last_error(folder(i) + ".log");
      continue;
    }
    rows[i].status = "done";
    const JsonValue summary = read_json_file(folder(i) + "/summary.json");
    rows[i].values = read_headlines(p, summary, folder(i));
    rows[i].build = variant_build(summary);
  }
  write_tables(s, rows, dir);
  if (o.progress) std::printf("  written: %s/{study.md, study.csv, summary.json}\n", dir.c_str());
  if (failed) throw RunFailed("study " + s.name + ": " + std::to_string(failed) + " of " + std::to_string(ran) + " variants failed (see study.md)");
}

}  // namespace crushlab
