// The soak: a 100 000-frame stream through the real CLI, twice (bounded memory, identical output). Label `soak`,
// run by `make soak` and its own `.ci/run` stage, not by `make test` (which runs the same check on 5 000 frames).
#include "cli/long_stream.hpp"

namespace tmtrack::test {
namespace {

TEST(CliSoak, HundredThousandFrameStreamHasBoundedMemoryAndIsReproducible) { check_long_stream(100000, 16.0); }

}  // namespace
}  // namespace tmtrack::test
