#pragma once
// What a fuzz target does when a contract does not hold: say which, then
// abort, so that libFuzzer (or the corpus driver) reports the input.

#include <cstdio>
#include <cstdlib>

#define MBC_FUZZ_CHECK(cond)                                                           \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: contract broken: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                    \
    }                                                                                  \
  } while (0)
