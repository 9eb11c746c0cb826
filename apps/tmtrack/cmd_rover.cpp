// `tmtrack rover follow|avoid`: the rover behaviours of Mishra et al. 2013, Section IV, as closed loops on the
// rendered ground scene (servo/rover_loop.hpp), with a per-step CSV, plots, a JSON summary and an optional video.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/plot.hpp"
#include "tmtrack/io/annotated_video.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/servo/rover_loop.hpp"

namespace tmtrack::cli {
namespace {

struct RoverOptions {
  std::string behaviour;
  std::string config;
  std::vector<std::string> sets;
  std::string out = "rover_out";
  std::string json;
  std::string video;
  std::string perception;
  std::string tracker;
  std::optional<double> duration_s;
  std::optional<double> dt_s;
  std::optional<int> seed;
  bool quiet = false;
};

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "nan"; }

/// A figure of the summary: null in the JSON, "n/a" in the text, where nothing was measured.
nlohmann::ordered_json json_or_null(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

constexpr const char* kRoverCsvHeader =
    "step,t_s,rover_x_m,rover_y_m,rover_heading_rad,object_x_m,object_y_m,measured_x_m,measured_y_m,"
    "estimate_x_m,estimate_y_m,estimate_vx_m_s,estimate_vy_m_s,status,score,visible_fraction,box_x,box_y,box_w,"
    "box_h,avoiding,wheel_left_m_s,wheel_right_m_s,speed_m_s,turn_rate_rad_s,distance_m,clearance_m\n";

std::string rover_csv_row(const RoverStep& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Box b = s.box.value_or(Box{nan, nan, nan, nan});
  const Vec2 e = s.has_estimate ? s.estimate : Vec2{nan, nan};
  const Vec2 ev = s.has_estimate ? s.estimate_velocity : Vec2{nan, nan};
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.index,
                     num(s.t_s), num(s.rover.x_m), num(s.rover.y_m), num(s.rover.heading_rad), num(s.object.x),
                     num(s.object.y), num(s.measured.x), num(s.measured.y), num(e.x), num(e.y), num(ev.x), num(ev.y),
                     to_string(s.status), num(s.score), num(s.visible_fraction), num(b.x), num(b.y), num(b.width),
                     num(b.height), s.avoiding ? 1 : 0, num(s.wheels.left), num(s.wheels.right), num(s.speed_m_s),
                     num(s.turn_rate_rad_s), num(s.distance_m), num(s.clearance_m));
}

// Axis ranges with the same metres per pixel on both axes (the plot area is about width × height pixels).
void equal_axes(LineChart& chart) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Series& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  const double aspect = 0.8 * chart.width_px / (0.8 * chart.height_px);
  const double cx = (x0 + x1) / 2.0, cy = (y0 + y1) / 2.0;
  double w = (x1 - x0) + 1.0, h = (y1 - y0) + 1.0;
  if (w / h > aspect) h = w / aspect;
  else w = h * aspect;
  chart.x_range = {{cx - w / 2.0, cx + w / 2.0}};
  chart.y_range = {{cy - h / 2.0, cy + h / 2.0}};
}

void write_plots(const RoverLoopResult& r, const std::optional<RoverLoopResult>& straight, const RoverLoopParams& p,
                 const std::filesystem::path& dir, const std::string& name) {
  std::vector<double> t, rx, ry, ox, oy, mx, my, dist, dist_est, clear;
  for (const RoverStep& s : r.steps) {
    t.push_back(s.t_s);
    rx.push_back(s.rover.x_m);
    ry.push_back(s.rover.y_m);
    ox.push_back(s.object.x);
    oy.push_back(s.object.y);
    mx.push_back(s.measured.x);
    my.push_back(s.measured.y);
    dist.push_back(s.distance_m);
    dist_est.push_back(s.has_estimate ? std::hypot(s.estimate.x - s.rover.x_m, s.estimate.y - s.rover.y_m)
                                      : std::numeric_limits<double>::quiet_NaN());
    clear.push_back(s.clearance_m);
  }
  const std::string how =
      r.perception == RoverPerception::truth ? std::string("true positions") : r.tracker + " perception";
  LineChart paths{.title = fmt::format("rover {} ({}): top-down paths", name, how),
                  .x_label = "x (m)",
                  .y_label = "y (m)",
                  .series = {{"rover", rx, ry, Series::Style::lines},
                             {"object (true)", ox, oy, Series::Style::lines},
                             {"object (measured)", mx, my, Series::Style::points}}};
  if (straight) {
    std::vector<double> sx, sy;
    for (const RoverStep& s : straight->steps) {
      sx.push_back(s.rover.x_m);
      sy.push_back(s.rover.y_m);
    }
    paths.series.push_back({"rover driving straight", sx, sy, Series::Style::lines});
  }
  equal_axes(paths);
  write_png(paths, dir / (name + "_paths.png"));

  const std::vector<double> ends{t.front(), t.back()};
  if (r.behaviour == RoverBehaviour::follow) {
    const double d = p.follow.following_distance_m, band = p.follow.distance_band_m;
    LineChart chart{.title = fmt::format("rover follow ({}): distance to the object", how),
                    .x_label = "time (s)",
                    .y_label = "distance (m)",
                    .series = {{"true distance", t, dist, Series::Style::lines},
                               {"estimated distance", t, dist_est, Series::Style::points},
                               {"band", ends, {d + band, d + band}, Series::Style::lines},
                               {"band", ends, {d - band, d - band}, Series::Style::lines},
                               {"settled", {p.settle_s, p.settle_s}, {d - 2 * band, d + 2 * band},
                                Series::Style::lines}}};
    write_png(chart, dir / "follow_distance.png");
  } else {
    LineChart chart{.title = fmt::format("rover avoid ({}): clearance to the obstacle", how),
                    .x_label = "time (s)",
                    .y_label = "clearance (m)",
                    .series = {{"velocity obstacles", t, clear, Series::Style::lines}}};
    if (straight) {
      std::vector<double> st, sc;
      for (const RoverStep& s : straight->steps) {
        st.push_back(s.t_s);
        sc.push_back(s.clearance_m);
      }
      chart.series.push_back({"driving straight", st, sc, Series::Style::lines});
    }
    chart.series.push_back({"safety margin", ends, {p.avoid.safety_margin_m, p.avoid.safety_margin_m},
                            Series::Style::lines});
    chart.series.push_back({"contact", ends, {0.0, 0.0}, Series::Style::lines});
    write_png(chart, dir / "avoid_clearance.png");
  }
}

void run_rover(const RoverOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  check_config(config);
  RoverLoopParams p;
  apply_params(p, config.section("rover"), "rover");
  apply_params(p.follow, config.section("follow"), "follow");
  apply_params(p.avoid, config.section("avoid"), "avoid");
  apply_params(p.scene, config.section("ground"), "ground");
  if (!o.perception.empty()) p.perception = o.perception == "truth" ? RoverPerception::truth : RoverPerception::tracker;
  if (!o.tracker.empty()) p.tracker = o.tracker;
  if (o.duration_s) p.duration_s = *o.duration_s;
  if (o.dt_s) p.dt_s = *o.dt_s;
  if (o.seed) p.seed = *o.seed;
  p.validate();
  warn_unread_sections(config, {"rover", "follow", "avoid", "ground", p.tracker});
  const RoverBehaviour behaviour = o.behaviour == "follow" ? RoverBehaviour::follow : RoverBehaviour::avoid;
  if (!o.video.empty() && p.perception == RoverPerception::truth) {
    throw Error("--video needs --perception tracker: with truth perception nothing is rendered");
  }

  const std::filesystem::path dir = o.out;
  make_output_folder(dir, "--out");
  if (!o.json.empty()) check_writable(o.json);
  install_interrupt_handler();  // from here on a signal ends the run at the next step, every output closed
  std::optional<AnnotatedVideo> video;
  if (!o.video.empty()) {
    check_writable(o.video);
    video.emplace(o.video, 1.0 / p.dt_s);
  }

  // The CSV is streamed step by step (BEHAVIOUR.csv.partial, renamed at the end), so an interrupt or a crash keeps
  // a complete line for every step done.
  StreamingFile csv(dir / (o.behaviour + ".csv"));
  csv.write(kRoverCsvHeader);
  Progress progress("rover " + o.behaviour, static_cast<std::size_t>(std::floor(p.duration_s / p.dt_s + 1e-9)));
  const RoverLoopResult r = run_rover_loop(
      behaviour, p, config.section(p.tracker),
      [&](const RoverStep& s, const cv::Mat& image) {
        csv.write(rover_csv_row(s));
        progress.update(s.index + 1);
        if (video && !image.empty()) {
          TrackResult tr;
          tr.box = s.box;
          tr.status = s.status;
          tr.score = s.score;
          video->write(image, s.index + 1, tr, s.true_box);
        }
        signal_hook(s.index + 1);
      },
      &interrupt_flag());
  // A signal during the last step stops nothing more, but the run was still interrupted.
  const bool interrupted = r.interrupted || interrupt_flag().load();
  progress.finish();
  csv.commit();
  if (video) video->close();
  std::optional<RoverLoopResult> straight;
  if (behaviour == RoverBehaviour::avoid) {
    RoverLoopParams reference = p;
    reference.perception = RoverPerception::truth;  // the straight run uses no perception at all
    reference.avoidance = false;
    straight = run_rover_loop(behaviour, reference);
  }

  const bool plots = plotting_available();
  if (plots) write_plots(r, straight, p, dir, o.behaviour);
  else spdlog::warn("gnuplot not found: no plots written");

  nlohmann::ordered_json summary = {
      {"behaviour", o.behaviour},
      {"perception", std::string(enum_names<RoverPerception>()[static_cast<std::size_t>(p.perception)])},
      {"tracker", r.tracker.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.tracker)},
      {"frames", r.frames},
      {"interrupted", interrupted},
      {"frames_tracked", r.frames_tracked},
      {"frames_visible", r.frames_visible},
      {"max_position_error_m", json_or_null(r.max_position_error_m)},
  };
  std::string line;
  if (behaviour == RoverBehaviour::follow) {
    // The figures after settle_s cover no step when the run stopped before it: none is printed, not 0 or inf.
    const bool settled = r.settled_steps > 0;
    summary["distance_band_violations"] =
        settled ? nlohmann::ordered_json(r.distance_band_violations) : nlohmann::ordered_json(nullptr);
    summary["distance_band_violations_total"] = r.distance_band_violations_total;
    summary["settle_s"] = p.settle_s;
    summary["settled_steps"] = r.settled_steps;
    summary["min_distance_m"] = json_or_null(r.min_distance_m);
    summary["max_distance_m"] = json_or_null(r.max_distance_m);
    const std::string range = settled ? fmt::format("{:.3f}–{:.3f} m", *r.min_distance_m, *r.max_distance_m)
                                      : std::string("n/a (no step reached it)");
    line = fmt::format("rover follow ({}): {} frames{}, tracked {}, distance {} after {:g} s, {} band violations ({} "
                       "over the whole run)",
                       summary["perception"].get<std::string>(), r.frames, interrupted ? " (interrupted)" : "",
                       r.frames_tracked, range, p.settle_s,
                       settled ? std::to_string(r.distance_band_violations) : std::string("n/a"),
                       r.distance_band_violations_total);
  } else {
    summary["min_clearance_m"] = r.min_clearance_m;
    summary["straight_min_clearance_m"] = straight->min_clearance_m;
    summary["reached_goal"] = r.reached_goal;
    summary["engaged_step"] = r.engaged_step ? nlohmann::ordered_json(*r.engaged_step) : nullptr;
    summary["obstacle_radius_m"] = r.obstacle_radius_m;
    line = fmt::format("rover avoid ({}): {} frames{}, tracked {}, min clearance {:.3f} m (driving straight: {:.3f} m), "
                       "goal {}",
                       summary["perception"].get<std::string>(), r.frames, interrupted ? " (interrupted)" : "",
                       r.frames_tracked, r.min_clearance_m,
                       straight->min_clearance_m, r.reached_goal ? "reached" : "not reached");
  }
  summary["params"] = {{"rover", to_json(param_entries(p))},
                       {"follow", to_json(param_entries(p.follow))},
                       {"avoid", to_json(param_entries(p.avoid))},
                       {"ground", to_json(param_entries(p.scene))}};
  const std::string text = summary.dump(2) + "\n";
  write_file_atomic(dir / (o.behaviour + ".json"), text);
  if (!o.json.empty()) write_file_atomic(o.json, text);
  if (!o.quiet) {
    std::cout << line << "\n";
    std::cout << fmt::format("  outputs    {}/{}.csv, {}.json{}{}\n", dir.string(), o.behaviour, o.behaviour,
                             plots ? fmt::format(", {}_paths.png, {}", o.behaviour,
                                                 behaviour == RoverBehaviour::follow ? "follow_distance.png"
                                                                                     : "avoid_clearance.png")
                                   : "",
                             video ? ", " + o.video : "");
  }
  if (interrupted || interrupt_flag().load()) {
    throw Interrupted(fmt::format("interrupted after {} steps; {}.csv and {}.json hold every step so far", r.frames,
                                  o.behaviour, o.behaviour));
  }
}

}  // namespace

void add_rover_command(CLI::App& app) {
  auto o = std::make_shared<RoverOptions>();
  auto* cmd = app.add_subcommand(
      "rover", "Simulate a rover behaviour in closed loop: render, track (rtm), command, drive (follow or avoid)");
  cmd->add_option("BEHAVIOUR", o->behaviour, "follow or avoid")->required()->check(CLI::IsMember({"follow", "avoid"}));
  cmd->add_option("-c,--config", o->config, "YAML configuration: sections rover, follow, avoid, ground, and one per "
                                            "tracker (see docs/servo.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable), e.g. rover.seed=2");
  cmd->add_option("-o,--out", o->out,
                  "Output folder: BEHAVIOUR.csv, BEHAVIOUR.json, BEHAVIOUR_paths.png, follow_distance.png or "
                  "avoid_clearance.png")
      ->capture_default_str();
  cmd->add_option("--json", o->json, "Also write the JSON summary here");
  cmd->add_option("--perception", o->perception,
                  "tracker (render and track, the default) or truth (the object's true position and velocity)")
      ->check(CLI::IsMember({"tracker", "truth"}));
  cmd->add_option("-t,--tracker", o->tracker, "Tracker name for tracker perception (default rtm)");
  cmd->add_option("--video", o->video, "Write the rover camera's frames with the tracked box (.avi or .mp4)");
  cmd->add_option("--duration", o->duration_s, "Simulated time, s (default 40; avoid stops at the goal)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--dt", o->dt_s, "Time step, s (default 0.05)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "Seed of the ground texture, clutter and noise (default 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", o->quiet, "Do not print the summary");
  cmd->callback([o] { run_rover(*o); });
}

}  // namespace tmtrack::cli
