// Two pieces of the core that the dense captures needed: NameIndex (a name's position in O(1),
// where Capture::find scans every name) against find() itself, and tune_allocator's respect for
// an allocator the user set (its effect on the output, none, is tested in tests/cli/cli_scale.cpp).
#include <doctest/doctest.h>

#include <optimark/support/allocator.hpp>
#include <optimark/types.hpp>

#include <cstdlib>
#include <string>
#include <vector>

#include "test_support.hpp"

using namespace optimark;

TEST_SUITE("core") {
  TEST_CASE("NameIndex: the position find() gives for every name - the first of a repeated one - -1 for others") {
    Capture c;
    c.marker_names = {"nose", "jaw_L", "jaw_R", "brow", "jaw_L", "chin"};
    const NameIndex index(c.marker_names);
    for (const std::string& n : c.marker_names) {
      CAPTURE(n);
      CHECK(index.find(n) == c.find(n));
    }
    CHECK(index.find("jaw_L") == 1);  // repeated: the first, as find()
    CHECK(index.find("chin") == 5);
    CHECK(index.find("") == -1);
    CHECK(index.find("Nose") == -1);  // names are case-sensitive, as find()
    CHECK(NameIndex({}).find("nose") == -1);
  }

  TEST_CASE("tune_allocator: left alone when the user set the allocator") {
#if defined(__GLIBC__)
    for (const char* v : {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_ARENA_MAX", "MALLOC_TOP_PAD_"}) {
      CAPTURE(v);
      const char* before = std::getenv(v);
      const std::string kept = before ? before : "";
      ::setenv(v, "131072", 1);
      CHECK(allocator_set_by_user());
      CHECK_FALSE(tune_allocator());
      if (before) ::setenv(v, kept.c_str(), 1);
      else ::unsetenv(v);
    }
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    const std::string kept = tunables ? tunables : "";
    ::setenv("GLIBC_TUNABLES", "glibc.malloc.arena_max=2", 1);
    CHECK(allocator_set_by_user());
    ::setenv("GLIBC_TUNABLES", "glibc.rtld.nns=2", 1);  // not the allocator's
    if (!std::getenv("MALLOC_MMAP_THRESHOLD_") && !std::getenv("MALLOC_TRIM_THRESHOLD_") &&
        !std::getenv("MALLOC_ARENA_MAX") && !std::getenv("MALLOC_TOP_PAD_"))
      CHECK_FALSE(allocator_set_by_user());
    if (tunables) ::setenv("GLIBC_TUNABLES", kept.c_str(), 1);
    else ::unsetenv("GLIBC_TUNABLES");
    // glibc takes every setting (the values the CLI uses); the sanitizers' allocator replaces
    // glibc's and refuses them all (its mallopt returns 0).
    AllocatorSettings s;
    s.arenas = 0;  // this test binary's threads keep their arenas
    if (!optimark_test::under_asan) CHECK(apply_allocator_settings(s));
#else
    MESSAGE("SKIPPED: the allocator settings are glibc's");
#endif
  }
}
