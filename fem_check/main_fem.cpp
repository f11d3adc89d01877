// Standalone `crushlab-fem <case.toml> [--output DIR] [--overwrite]` (same as `crushlab fem`).
#include "fem_command.hpp"

int main(int argc, char** argv) { return crushlab_fem_main(argc, argv); }
