// The one field list of every parameter section: values, descriptions, and the kind of error a bad entry gives.
#include <gtest/gtest.h>

#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/core/sections.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

struct Example {
  double gain = 2.0;
  int count = 3;
  bool on = true;
  void visit(FieldVisitor& v) {
    v.field("gain", gain, {"How strong.", "N/rad", "> 0"});
    v.field("count", count);  // a field without a description still works
    v.field("on", on, {"Switch.", "", ""});
  }
};

TEST(FieldList, EntriesCarryTheDescriptionOfEachField) {
  const auto entries = param_entries(Example{});
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].name, "gain");
  EXPECT_EQ(entries[0].value, "2");
  EXPECT_EQ(entries[0].meaning, "How strong.");
  EXPECT_EQ(entries[0].unit, "N/rad");
  EXPECT_EQ(entries[0].range, "> 0");
  EXPECT_EQ(entries[1].meaning, "");
  EXPECT_EQ(entries[2].kind, "bool");
}

TEST(FieldList, NestedFieldsKeepTheirDescriptionsUnderTheirPrefix) {
  const auto entries = section_params("rtm");
  bool found = false;
  for (const ParamEntry& e : entries) {
    if (e.name == "kalman_measurement_noise") {
      found = true;
      EXPECT_EQ(e.unit, "px");
      EXPECT_EQ(e.range, "> 0");
      EXPECT_NE(e.meaning.find("measured position"), std::string::npos) << e.meaning;
    }
  }
  EXPECT_TRUE(found);
}

// Every section but dtm (whose parameters are being redesigned) describes every field, and every number has the
// valid range its validate() checks.
TEST(FieldList, EverySectionDescribesEveryField) {
  for (const SectionInfo& s : param_sections()) {
    if (s.name == "dtm") continue;
    for (const ParamEntry& e : section_params(s.name)) {
      EXPECT_FALSE(e.meaning.empty()) << s.name << "." << e.name;
      if (e.kind == "number" || e.kind == "integer") {
        EXPECT_FALSE(e.range.empty()) << s.name << "." << e.name;
      }
    }
  }
}

TEST(FieldList, ChoicesListTheirNames) {
  for (const ParamEntry& e : section_params("tm")) {
    if (e.name == "method") {
      EXPECT_FALSE(e.choices.empty());
    }
  }
}

template <class F>
ErrorKind kind_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no Error thrown";
  return ErrorKind::other;
}

TEST(FieldList, ErrorsSayWhetherANameIsUnknownOrAValueInvalid) {
  EXPECT_EQ(kind_of([] { create_tracker("nope"); }), ErrorKind::unknown_name);
  EXPECT_EQ(kind_of([] { create_tracker("rtm", {{"nosuch", "1"}}); }), ErrorKind::unknown_name);
  EXPECT_EQ(kind_of([] { create_tracker("rtm", {{"window_scale", "50"}}); }), ErrorKind::invalid_value);
  EXPECT_EQ(kind_of([] { create_tracker("rtm", {{"window_scale", "abc"}}); }), ErrorKind::invalid_value);
  EXPECT_EQ(kind_of([] { section_params("nosuch"); }), ErrorKind::unknown_name);
  EXPECT_EQ(kind_of([] { section_params("pd", {{"kp", "-1"}}); }), ErrorKind::invalid_value);
  EXPECT_EQ(kind_of([] { create_tracker("tm")->update(cv::Mat(10, 10, CV_8UC1)); }), ErrorKind::other);
}

}  // namespace
}  // namespace tmtrack
