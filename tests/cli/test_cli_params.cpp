// `tmtrack trackers NAME` and `tmtrack params SECTION`: every field with its default, meaning, unit and range.
#include <gtest/gtest.h>

#include <sstream>

#include "cli_runner.hpp"
#include "tmtrack/sections.hpp"

namespace tmtrack::test {
namespace {

/// The lines of `r.output` that start a field (`section.name = value`), each with the line after it.
std::vector<std::pair<std::string, std::string>> fields_of(const CliResult& r, const std::string& section) {
  std::vector<std::string> lines;
  std::istringstream in(r.output);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<std::pair<std::string, std::string>> fields;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(section + ".", 0) == 0 && lines[i].find(" = ") != std::string::npos) {
      fields.emplace_back(lines[i], i + 1 < lines.size() ? lines[i + 1] : "");
    }
  }
  return fields;
}

/// Every field of `section` is printed, each with a description. dtm is left out: its parameters are being
/// redesigned, and described with the new design.
void expect_described(const std::string& command, const std::string& section) {
  const CliResult r = run_cli(command);
  ASSERT_EQ(r.exit_code, 0) << command << ": " << r.output;
  const auto fields = fields_of(r, section);
  EXPECT_EQ(fields.size(), section_params(section).size()) << command << ": " << r.output;
  for (const auto& [field, next] : fields) {
    EXPECT_EQ(next.find("(no description)"), std::string::npos) << command << ": " << field;
    EXPECT_EQ(next.rfind("    ", 0), 0u) << command << ": " << field << " has no indented description";
  }
}

TEST(CliParams, TrackersPrintADescriptionForEveryField) {
  for (const SectionInfo& s : param_sections()) {
    if (!s.tracker) continue;
    expect_described("trackers " + std::string(s.name), std::string(s.name));
  }
}

TEST(CliParams, ParamsPrintsADescriptionForEveryFieldOfEverySection) {
  for (const SectionInfo& s : param_sections()) {
    expect_described("params " + std::string(s.name), std::string(s.name));
  }
}

TEST(CliParams, UnitRangeAndWhatZeroMeansArePrinted) {
  const CliResult r = run_cli("params pd");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pd.dead_zone_rad = 0.01"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 disables it"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("unit: rad; valid: >= 0"), std::string::npos) << r.output;
  const CliResult rtm = run_cli("trackers rtm");
  EXPECT_NE(rtm.output.find("valid: 0 (off) or in [window_scale, 20]"), std::string::npos) << rtm.output;
}

TEST(CliParams, ListsTheSectionsAndRefusesAnUnknownOne) {
  const CliResult list = run_cli("params");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  for (const char* s : {"servo", "pd", "rover", "detector", "satellite", "ground", "rtm"}) {
    EXPECT_NE(list.output.find(std::string(s) + "\t"), std::string::npos) << s << ": " << list.output;
  }
  const CliResult bad = run_cli("params nosuch");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("unknown parameter section 'nosuch'; the sections are dtm,"), std::string::npos)
      << bad.output;
}

}  // namespace
}  // namespace tmtrack::test
