#include <cstdio>
#include <cstdlib>
#include <string>
#include "bench/contact_bench.hpp"
int main(int argc, char** argv) {
  crushlab::ContactBenchOptions o;
  o.packing = "../shared/bench/packing_25k.txt";
  if (argc > 1) o.threads = std::atoi(argv[1]);
  if (argc > 2) o.steps = std::atol(argv[2]);
  crushlab::run_contact_bench(o);
}
