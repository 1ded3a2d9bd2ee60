// libFuzzer's initialisation hook, linked into every fuzz binary (not the
// corpus tests): with CHASSIS_FUZZ_WRITE_SEEDS=DIR the binary writes the
// seeds it generates into DIR and exits, so run-fuzz.sh can start from them.
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("CHASSIS_FUZZ_WRITE_SEEDS")) {
    if (chassis_fuzz_write_seeds != nullptr) chassis_fuzz_write_seeds(dir);
    std::exit(0);
  }
  return 0;
}
