// The one field list of every parameter section: values, descriptions, and the kind of error a bad entry gives.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/sections.hpp"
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

// Every section describes every field, and every number has the
// valid range its validate() checks.
TEST(FieldList, EverySectionDescribesEveryField) {
  for (const SectionInfo& s : param_sections()) {
    for (const ParamEntry& e : section_params(s.name)) {
      EXPECT_FALSE(e.meaning.empty()) << s.name << "." << e.name;
      if (e.kind == "number" || e.kind == "integer") {
        EXPECT_FALSE(e.range.empty()) << s.name << "." << e.name;
      }
    }
  }
}

/// Values just outside a documented range ("in [a, b]", "in (a, b]", "> a", ">= a", ...), or none when the range
/// is not of that form (a rule naming another field, a choice).
std::vector<double> outside(const ParamEntry& e) {
  static const std::regex interval(R"(in ([\[(])(-?[0-9.e]+), (-?[0-9.e]+)([\])]))");
  static const std::regex bound(R"((>=?) (-?[0-9.e]+))");
  const bool integer = e.kind == "integer";
  std::smatch m;
  std::vector<double> values;
  if (std::regex_match(e.range, m, interval)) {
    const double a = std::stod(m[2]), b = std::stod(m[3]);
    const double step = integer ? 1.0 : std::max(1e-6, (b - a) * 1e-3);
    values = {m[1] == "(" ? a : a - step, m[4] == ")" ? b : b + step};
  } else if (std::regex_match(e.range, m, bound)) {
    const double a = std::stod(m[2]);
    values = {m[1] == ">" ? a : a - (integer ? 1.0 : std::max(1e-6, std::abs(a) * 1e-3))};
  }
  return values;
}

std::string text(double v, bool integer) {
  if (integer) return std::to_string(static_cast<long long>(std::llround(v)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The documented range is the one validate() enforces: a value just outside it is refused, by a message that
// names the field (and states the same rule). Every section; fields whose range names another field are
// not checked here.
TEST(FieldList, DocumentedRangesAreTheValidatedOnes) {
  int checked = 0;
  for (const SectionInfo& s : param_sections()) {
    for (const ParamEntry& e : section_params(s.name)) {
      for (double v : outside(e)) {
        if (e.kind == "integer" && std::abs(v) > 2e9) continue;
        const std::string value = text(v, e.kind == "integer");
        try {
          section_params(s.name, {{e.name, value}});
          ADD_FAILURE() << s.name << "." << e.name << " = " << value << " accepted; documented range " << e.range;
        } catch (const Error& err) {
          EXPECT_EQ(err.kind(), ErrorKind::invalid_value) << err.what();
          // a nested struct's field (rtm's `kalman_q`) is named by its own section in the message (`kalman.q`)
          std::string nested = e.name;
          if (const auto u = nested.find('_'); u != std::string::npos) nested[u] = '.';
          const std::string what = err.what();
          EXPECT_TRUE(what.find(e.name) != std::string::npos || what.find(nested) != std::string::npos) << what;
          EXPECT_NE(std::string(err.what()).find(e.range), std::string::npos)
              << s.name << "." << e.name << ": documented " << e.range << ", validate says: " << err.what();
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200);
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

// A whole number too large for an int is reported with what the field accepts, not as "must be an integer".
TEST(FieldList, IntegerOutOfRangeSaysTheFieldsRange) {
  const auto message = [](const auto& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message([] {
              Example e;
              apply_params(e, {{"count", "99999999999"}}, "example");
            }),
            "parameter example.count must be an integer in [-2147483648, 2147483647], got '99999999999'");
  EXPECT_EQ(message([] { (void)section_params("dtm", {{"max_coasting_frames", "-99999999999"}}); }),
            "parameter dtm.max_coasting_frames must be an integer >= 0 (0 = no limit), got '-99999999999'");
  // Not a whole number at all: still "an integer".
  EXPECT_EQ(message([] { (void)section_params("dtm", {{"max_coasting_frames", "2.5"}}); }),
            "parameter dtm.max_coasting_frames must be an integer, got '2.5'");
}

}  // namespace
}  // namespace tmtrack
