// `tmtrack servo`: the closed-loop TSR approach (Cai et al. 2015, Sections 3–4) with CSV, plots and a summary.
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/plot.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/servo/tsr_approach.hpp"

namespace tmtrack::cli {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct ServoOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string controller;
  std::string tracker;
  std::string out = "servo_out";
  std::string json;
  bool quiet = false;
};

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "nan"; }

constexpr const char* kServoCsvHeader =
    "step,t_s,range_m,y_m,z_m,vy_m_s,vz_m_s,alpha_true_deg,beta_true_deg,alpha_measured_deg,beta_measured_deg,"
    "u_true,v_true,u_measured,v_measured,in_view,status,score,force_y_n,force_z_n,rescaled\n";

std::string servo_csv_row(const TsrStep& s) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.index, num(s.t_s),
                     num(s.range_m), num(s.y_m), num(s.z_m), num(s.vy_m_s), num(s.vz_m_s), num(s.truth.alpha * kDeg),
                     num(s.truth.beta * kDeg), num(s.measured.alpha * kDeg), num(s.measured.beta * kDeg),
                     num(s.true_centre.x), num(s.true_centre.y), num(s.measured_centre.x), num(s.measured_centre.y),
                     s.in_view ? 1 : 0, to_string(s.status), num(s.score), num(s.force_y_n), num(s.force_z_n),
                     s.rescaled ? 1 : 0);
}

void write_plots(const TsrApproachResult& r, const TsrApproachParams& p, const std::filesystem::path& dir) {
  std::vector<double> t, a_true, a_meas, b_true, b_meas, range, y_true, y_meas, z_true, z_meas, fy, fz;
  for (const TsrStep& s : r.steps) {
    t.push_back(s.t_s);
    a_true.push_back(s.truth.alpha * kDeg);
    a_meas.push_back(s.measured.alpha * kDeg);
    b_true.push_back(s.truth.beta * kDeg);
    b_meas.push_back(s.measured.beta * kDeg);
    range.push_back(s.range_m);
    y_true.push_back(s.y_m);
    z_true.push_back(s.z_m);
    // The path as the camera measures it: the bearing times the (known) range.
    y_meas.push_back(s.range_m * std::tan(s.measured.alpha));
    z_meas.push_back(s.range_m * std::tan(s.measured.beta));
    fy.push_back(s.force_y_n);
    fz.push_back(s.force_z_n);
  }
  const std::string mode = p.controller ? "controller on" : "controller off";
  LineChart angles{.title = "Azimuth and site angles (Cai et al. 2015, Figure 9), " + mode,
                   .x_label = "time (s)",
                   .y_label = "angle (deg)",
                   .series = {{"alpha true", t, a_true, Series::Style::lines},
                              {"alpha measured", t, a_meas, Series::Style::points},
                              {"beta true", t, b_true, Series::Style::lines},
                              {"beta measured", t, b_meas, Series::Style::points}}};
  write_png(angles, dir / "angles.png");
  LineChart path{.title = "Real vs measured path (Cai et al. 2015, Figure 11), " + mode,
                 .x_label = "range (m)",
                 .y_label = "offset (m)",
                 .series = {{"y real", range, y_true, Series::Style::lines},
                            {"y measured", range, y_meas, Series::Style::points},
                            {"z real", range, z_true, Series::Style::lines},
                            {"z measured", range, z_meas, Series::Style::points}}};
  write_png(path, dir / "path.png");
  LineChart forces{.title = "Eq. (19) forces, " + mode,
                   .x_label = "time (s)",
                   .y_label = "force (N)",
                   .series = {{"F_y", t, fy, Series::Style::steps}, {"F_z", t, fz, Series::Style::steps}}};
  write_png(forces, dir / "forces.png");
}

void run_servo(const ServoOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  check_config(config);
  TsrApproachParams params;
  apply_params(params, config.section("servo"), "servo");
  apply_params(params.pd, config.section("pd"), "pd");
  if (config.section("pd").count("sample_time_s") == 0) params.pd.sample_time_s = params.sample_time_s;
  if (!o.controller.empty()) params.controller = o.controller == "on";
  if (!o.tracker.empty()) params.tracker = o.tracker;
  params.validate();
  warn_unread_sections(config, {"servo", "pd", "satellite", params.tracker});
  SatelliteSceneParams scene;
  apply_params(scene, config.section("satellite"), "satellite");
  scene.validate();

  const std::filesystem::path dir = o.out;
  make_output_folder(dir, "--out");
  if (!o.json.empty()) check_writable(o.json);

  install_interrupt_handler();  // from here on a signal ends the run at the next step, every output closed
  // The CSV is streamed step by step (servo.csv.partial, renamed at the end), so an interrupt or a crash keeps
  // a complete line for every step done.
  StreamingFile csv(dir / "servo.csv");
  csv.write(kServoCsvHeader);
  Progress progress("servo", std::nullopt);
  const TsrApproachResult r = run_tsr_approach(
      params, scene, config.section(params.tracker),
      [&](const TsrStep& s) {
        csv.write(servo_csv_row(s));
        progress.update(s.index + 1);
        signal_hook(s.index + 1);
      },
      &interrupt_flag());
  // A signal during the last step stops nothing more, but the run was still interrupted.
  const bool interrupted = r.interrupted || interrupt_flag().load();
  progress.finish();
  csv.commit();

  const bool plots = plotting_available();
  if (plots) write_plots(r, params, dir);
  else spdlog::warn("gnuplot not found: no plots written");

  nlohmann::ordered_json summary = {
      {"controller", params.controller ? "on" : "off"},
      {"tracker", r.tracker},
      {"frames", r.frames},
      {"interrupted", interrupted},
      {"frames_target_in_view", r.frames_target_in_view},
      {"first_frame_out_of_view", r.first_frame_out_of_view},
      {"frames_tracked", r.frames_tracked},
      {"template_rescales", r.rescales},
      {"final_range_m", r.final_range_m},
      {"final_lateral_offset_m", r.final_lateral_offset_m},
      {"max_abs_alpha_deg", r.max_abs_alpha_deg},
      {"max_abs_beta_deg", r.max_abs_beta_deg},
      {"max_bearing_error_deg", r.max_bearing_error_deg ? nlohmann::ordered_json(*r.max_bearing_error_deg)
                                                        : nlohmann::ordered_json(nullptr)},
      {"thruster_firings", r.thruster_firings},
      {"thruster_active_steps", r.thruster_active_steps},
      {"impulse_n_s", r.impulse_n_s},
      {"half_fov_deg", {params.camera().half_fov_x() * kDeg, params.camera().half_fov_y() * kDeg}},
      {"servo", to_json(param_entries(params))},
      {"pd", to_json(param_entries(params.pd))},
  };
  const std::string text = summary.dump(2) + "\n";
  write_file_atomic(dir / "summary.json", text);
  if (!o.json.empty()) write_file_atomic(o.json, text);

  if (!o.quiet) {
    std::cout << fmt::format("servo ({}, controller {}): {} frames{}, target in view {}, tracked {}\n", r.tracker,
                             params.controller ? "on" : "off", r.frames, interrupted ? " (interrupted)" : "",
                             r.frames_target_in_view, r.frames_tracked);
    std::cout << fmt::format("  final      range {:.1f} m, lateral offset {:.3f} m\n", r.final_range_m,
                             r.final_lateral_offset_m);
    std::cout << fmt::format("  angles     max |alpha| {:.2f} deg, max |beta| {:.2f} deg, max error {}\n",
                             r.max_abs_alpha_deg, r.max_abs_beta_deg,
                             r.max_bearing_error_deg ? fmt::format("{:.3f} deg", *r.max_bearing_error_deg)
                                                     : std::string("n/a (no step tracked with the target in view)"));
    std::cout << fmt::format("  thrusters  {} firings, {} active steps, {:.2f} N s\n", r.thruster_firings,
                             r.thruster_active_steps, r.impulse_n_s);
    std::cout << fmt::format("  outputs    {}/servo.csv, summary.json{}\n", dir.string(),
                             plots ? ", angles.png, path.png, forces.png" : "");
  }
  if (interrupted || interrupt_flag().load()) {
    throw Interrupted(fmt::format("interrupted after {} steps; servo.csv and summary.json hold every step so far",
                                  r.frames));
  }
}

}  // namespace

void add_servo_command(CLI::App& app) {
  auto o = std::make_shared<ServoOptions>();
  auto* cmd = app.add_subcommand("servo", "Simulate the closed-loop TSR approach: render, track, angles, PD control");
  cmd->add_option("-c,--config", o->config,
                  "YAML configuration: sections servo, pd, satellite and one per tracker (see docs/servo.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable), e.g. pd.kp=300");
  cmd->add_option("--controller", o->controller, "Close the loop (on, the default) or let the robot drift (off)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("-t,--tracker", o->tracker, "Tracker name (default dtm; any name of `tmtrack trackers`)");
  cmd->add_option("-o,--out", o->out, "Output folder: servo.csv, summary.json, angles.png, path.png, forces.png")
      ->capture_default_str();
  cmd->add_option("--json", o->json, "Also write the JSON summary here");
  cmd->add_flag("-q,--quiet", o->quiet, "Do not print the summary");
  cmd->callback([o] { run_servo(*o); });
}

}  // namespace tmtrack::cli
