// Checkpoints of a crushing series, so that a long series can be resumed after an interruption
// (`crushlab crush <case> --resume`). Each finished test is written at once to
// "<results dir>.checkpoint/test_NNNN.bin" (temporary file + rename, so a file is complete or
// absent), next to "case.toml", the case text the series was started with. A resumed series
// loads the finished tests and runs only the others; the checkpoint folder is removed once the
// results folder is complete. Binary format: magic "CRUSHCK1", then the fields of
// CrushTestResult in declaration order (little-endian, sizes as uint64).
#pragma once
#include <string>

#include "crush/single_grain_crush.hpp"
#include "io/checkpoint_file.hpp"

namespace crushlab {

void write_test_checkpoint(const std::string& path, const CrushTestResult& r);
// Throws std::runtime_error naming the file if it is not a complete checkpoint; `hint` ends the
// message (as read_checkpoint_file's).
CrushTestResult read_test_checkpoint(const std::string& path, const std::string& hint = kStartAfreshHint);

}  // namespace crushlab
