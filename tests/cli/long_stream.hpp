#pragma once
// The long-stream check shared by the CLI robustness test (5 000 frames, in `make test`) and the soak (100 000
// frames, `make soak`): `tmtrack track` over a rendered stream twice, with bounded memory and identical output.
// Nothing here depends on time: the runs are as slow as the machine is loaded.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack::test {

/// Tracks `frames` rendered 96x72 satellite frames with `tm` twice; the resident memory may grow by less than
/// `max_growth_mib` over a run, and both runs must write the same results and scores.
inline void check_long_stream(int frames, double max_growth_mib) {
  namespace fs = std::filesystem;
  const fs::path dir = fresh_dir("stream_" + std::to_string(frames));
  const std::string source = "'synth:satellite?frames=" + std::to_string(frames) + "&size=96x72'";
  auto run = [&](const std::string& tag) {
    const CliResult r = run_cli("track " + source + " -t tm -q -o " + (dir / (tag + ".txt")).string() + " --json " +
                                (dir / (tag + ".json")).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json j;
    std::ifstream(dir / (tag + ".json")) >> j;
    return j;
  };
  const nlohmann::json a = run("a");
  const nlohmann::json b = run("b");
  ASSERT_TRUE(a.contains("frames") && b.contains("frames"));
  EXPECT_EQ(a["frames"], frames);
  const double start = a["resident_mib"]["start"], end = a["resident_mib"]["end"];
  std::cout << "[ stream   ] resident memory " << start << " MiB at start, " << end << " MiB after " << frames
            << " frames\n";
  EXPECT_LT(end - start, max_growth_mib);  // 8 bytes of timing per frame plus ground truth; no frames kept
  EXPECT_EQ(read_text_file(dir / "a.txt"), read_text_file(dir / "b.txt"));  // identical output on every run
  EXPECT_EQ(a["auc"], b["auc"]);
}

}  // namespace tmtrack::test
