// What the CLI says about itself and its input: --version, the usage line, the kind of source in the summary.
#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "tmtrack/version.hpp"

namespace tmtrack::test {
namespace {

TEST(CliInfo, VersionPrintsTheProjectVersion) {
  const CliResult r = run_cli("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, std::string("tmtrack ") + kVersion + "\n");
  EXPECT_EQ(std::string(kVersion), std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                                       std::to_string(kVersionPatch));
}

TEST(CliInfo, UsageLineNamesTmtrackNotThePathOfTheBinary) {
  for (const std::string& args : {std::string("--help"), std::string("track --help"), std::string("servo --help")}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("Usage: tmtrack"), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(r.output.find(TMTRACK_CLI), std::string::npos) << args << ": " << r.output;
  }
}

TEST(CliInfo, SyntheticSourceIsNamedAsSuch) {
  const CliResult r = run_cli("track 'synth:satellite?frames=3&size=96x72' -t tm");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tm on satellite (synthetic scene, 3 frames)"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace tmtrack::test
