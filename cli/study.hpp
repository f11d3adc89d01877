// `crushlab study <study.toml>` and `crushlab check <study.toml>` (docs/studies.md): a study names
// a base case (a crushing series or an oedometer test) and its variants — [[variant]] tables of
// overrides with a label, and/or a [sweep] of keys with value lists (factorial or zipped) — with
// optional reference values per variant. Every variant is read through its protocol's checked
// reader before anything runs; then the variants run as a queue of one-thread child processes
// (`crushlab <protocol> <base> --set ... --output <study>/variants/<label>`), each with its own
// results folder and checkpoint, and the study table (study.md, study.csv, summary.json, plots)
// is made from their results only, so that a killed and resumed study gives the same table.
#pragma once
#include <string>

#include <toml++/toml.h>

#include "io/key_docs.hpp"
#include "io/run_options.hpp"

namespace crushlab {

// RunOptions: resume continues unfinished variants and keeps finished ones, overwrite runs every
// variant afresh, an empty output is the study's output key.
struct StudyOptions : RunOptions {
  int jobs = 0;            // runs at a time; 0: the core count
  std::string self;        // this executable (the variants run as its child processes)
};

// The study's key table (`crushlab keys study`).
const KeySchema& study_keys();
// A study file has a base case (the tables that tell the case kinds apart are not at its top).
bool is_study_table(const toml::table& t);
// The kind of case a file is, from its tables: scene, calibration, oedometer, bridge, fem, crush,
// generation, or study; CaseError when it cannot be told.
std::string case_kind(const std::string& file);
// Validates every variant through its protocol's reader and prints each variant's estimated
// cost (particle-steps and hours from the rates of the committed runs under docs/); writes nothing.
void check_study(const std::string& file, const std::string& self, int jobs);
// Runs the study; throws CaseError (exit 1) for a bad study before anything runs, QuietExit(4)
// when a variant failed (the others ran; the table shows which failed and why).
void run_study(const std::string& file, const StudyOptions& o);

}  // namespace crushlab
