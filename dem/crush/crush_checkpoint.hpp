// Checkpoints of a crushing series, so that a long series can be resumed after an interruption
// (`crushlab crush <case> --resume`). Each finished test is written at once to
// "<results dir>.checkpoint/test_NNNN.bin" (temporary file + rename, so a file is complete or
// absent), next to "case.toml", the case text the series was started with. A resumed series
// loads the finished tests and runs only the others; the checkpoint folder is removed once the
// results folder is complete. Binary format (io/checkpoint_file.hpp): magic "CRUSHCK3", the
// fields of CrushTestResult in the order of crush_checkpoint.cpp's fields() (sizes as uint64, the
// machine's byte order), an FNV-1a hash of them and the magic again. "CRUSHCK2" files (before
// gamma0 and the per-bond break record, 2026-12-25) are still read.
#pragma once
#include <string>

#include "crush/single_grain_crush.hpp"
#include "io/checkpoint_file.hpp"

namespace crushlab {

void write_test_checkpoint(const std::string& path, const CrushTestResult& r);
// Throws std::runtime_error naming the file if it is not a complete checkpoint; `hint` ends the
// message (as read_checkpoint_file's).
CrushTestResult read_test_checkpoint(const std::string& path, const std::string& hint = kStartAfreshHint);
// The fields of a result, in the order of the format above: a test in progress writes them with its
// state (single_grain_crush.cpp, CrushTestCheckpoint).
void visit_test_result(BinaryOut& o, CrushTestResult& r);
void visit_test_result(BinaryIn& i, CrushTestResult& r);

}  // namespace crushlab
