// The key of a result set (issue 19): FNV-1a 64 of the canonical JSON of the tracker's full parameter set, the same
// on every run, build and machine, and equal exactly when the resolved parameters are.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/experiment.hpp"

namespace tmtrack::test {
namespace {

TEST(ResultKeys, Fnv1aMatchesTheReferenceVectors) {
  // Fowler, Noll, Vo: the 64-bit FNV-1a test vectors of the reference implementation (fnv_test.c).
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(ResultKeys, KeyIsOfTheResolvedParameters) {
  const ResultSet defaults = make_result_set("dtm");
  EXPECT_EQ(defaults.key.size(), 12u);
  EXPECT_EQ(defaults.label, "dtm");
  // A default given explicitly, or a number written otherwise, resolves to the same parameters: the same key.
  EXPECT_EQ(make_result_set("dtm", {{"window_scale", "2"}}).key, defaults.key);
  EXPECT_EQ(make_result_set("dtm", {{"window_scale", "2.0"}}).key, defaults.key);
  EXPECT_NE(make_result_set("dtm", {{"window_scale", "3"}}).key, defaults.key);
  EXPECT_EQ(make_result_set("dtm", {{"window_scale", "3"}, {"verify", "false"}}).key,
            make_result_set("dtm", {{"verify", "false"}, {"window_scale", "3"}}).key);
  // Two trackers never share a key, even with the same (here: empty) overrides.
  EXPECT_NE(make_result_set("kcf").key, make_result_set("mosse").key);
  // The hashed text names the tracker and every field.
  const auto j = nlohmann::json::parse(defaults.params_json);
  EXPECT_EQ(j["tracker"], "dtm");
  EXPECT_EQ(j["params"]["window_scale"], "2");
  EXPECT_EQ(j["params"]["verify"], "true");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(defaults.params_json)));
  EXPECT_EQ(defaults.key, std::string(hex, 12));
}

TEST(ResultKeys, UnknownFieldOrBadValueIsRejected) {
  EXPECT_THROW(make_result_set("dtm", {{"no_such_field", "1"}}), Error);
  EXPECT_THROW(make_result_set("dtm", {{"window_scale", "abc"}}), Error);
  EXPECT_THROW(make_result_set("no_such_tracker"), Error);
}

TEST(ResultKeys, LabelsNameTheKeyOnlyWhenATrackerHasSeveralSets) {
  std::vector<ResultSet> sets = {make_result_set("dtm"), make_result_set("dtm", {{"verify", "false"}}),
                                 make_result_set("tm")};
  label_result_sets(sets);
  EXPECT_EQ(sets[0].label, "dtm@" + sets[0].key);
  EXPECT_EQ(sets[1].label, "dtm@" + sets[1].key);
  EXPECT_EQ(sets[2].label, "tm");
}

}  // namespace
}  // namespace tmtrack::test
