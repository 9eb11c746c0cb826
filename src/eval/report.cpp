#include "tmtrack/eval/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/plot.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/track_csv.hpp"

namespace tmtrack {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

std::string fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string base64(const std::string& data) {
  static constexpr char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(data[i]) << 16) | (static_cast<unsigned char>(data[i + 1]) << 8) |
                       static_cast<unsigned char>(data[i + 2]);
    out += {table[(v >> 18) & 63], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63]};
  }
  if (i + 1 == data.size()) {
    const unsigned v = static_cast<unsigned char>(data[i]) << 16;
    out += {table[(v >> 18) & 63], table[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == data.size()) {
    const unsigned v = (static_cast<unsigned char>(data[i]) << 16) | (static_cast<unsigned char>(data[i + 1]) << 8);
    out += {table[(v >> 18) & 63], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A figure of an aggregate, or "–" when no sequence went into it (an attribute no finished run has).
std::string figure(const AggregateResult& a, double v, int digits = 3) {
  return a.sequences ? fixed(v, digits) : "–";
}

/// The number of sequences an attribute's row averages: the most any tracker has results on.
std::size_t attribute_sequences(const std::vector<AggregateResult>& list) {
  std::size_t n = 0;
  for (const auto& a : list) n = std::max(n, a.sequences);
  return n;
}

/// A number, or null when it is not finite (a rate without frames, a threshold no prediction reaches).
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The claim measures of a sequence or of pooled sequences, as JSON keys (metrics.hpp defines them).
void add_claims_json(json& j, const ClaimScores& c, const LongTermPoint& best, bool present) {
  j["claimed_frames"] = present ? json(c.claimed) : json(nullptr);
  j["false_claims"] = present ? json(c.false_claims) : json(nullptr);
  j["false_claim_rate"] = present ? finite_or_null(c.false_claim_rate()) : json(nullptr);
  j["unclaimed_frames"] = present ? json(c.unclaimed) : json(nullptr);
  j["missed_frames"] = present ? json(c.missed) : json(nullptr);
  j["missed_rate"] = present ? finite_or_null(c.missed_rate()) : json(nullptr);
  j["claimed_without_truth"] = present ? json(c.claimed_absent) : json(nullptr);
  j["visible_frames"] = present ? json(c.visible) : json(nullptr);
  j["lt_precision"] = present ? json(best.precision) : json(nullptr);
  j["lt_recall"] = present ? json(best.recall) : json(nullptr);
  j["lt_f"] = present ? json(best.f) : json(nullptr);
  j["lt_threshold"] = present ? finite_or_null(best.threshold) : json(nullptr);
}

json aggregate_json(const AggregateResult& a, bool with_curve = false) {
  // Without a sequence there is no figure: null, not a 0 that reads as a measured failure.
  const auto value = [&](double v) { return a.sequences ? json(v) : json(nullptr); };
  json j = {{"sequences", a.sequences},
          {"auc", value(a.auc)},
          {"precision20", value(a.precision20)},
          {"normalized_precision", value(a.normalised_precision)},
          {"mean_iou", value(a.mean_iou)},
          {"fps", a.fps},  // mean of per-sequence fps, kept for compatibility; quote mean_ms_per_frame
          {"mean_ms_per_frame", a.mean_ms},
          {"p99_ms_per_frame", a.p99_ms},
          {"fps_frame_weighted", a.mean_ms > 0 ? 1000.0 / a.mean_ms : 0.0},
          {"timed_frames", a.timed_frames},
          {"result_lines", a.result_lines},
          {"frames_scored", a.frames_scored},
          {"success_curve", a.success},
          {"precision_curve", a.precision}};
  j["claim_sequences"] = a.claim_sequences;
  add_claims_json(j, a.claims, a.long_term.best, a.claim_sequences > 0);
  if (with_curve) {
    json t = json::array(), pr = json::array(), re = json::array(), f = json::array();
    for (const auto& p : a.long_term.curve) {
      t.push_back(p.threshold);
      pr.push_back(p.precision);
      re.push_back(p.recall);
      f.push_back(p.f);
    }
    j["long_term_curve"] = {{"threshold", t}, {"precision", pr}, {"recall", re}, {"f", f}};
  }
  return j;
}

/// "38.9 % (1241/3188)": a rate with its counts; "–" without frames.
std::string rate_text(std::size_t part, std::size_t whole) {
  if (whole == 0) return "–";
  return fixed(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + " % (" + std::to_string(part) +
         "/" + std::to_string(whole) + ")";
}

std::string false_claim_text(const AggregateResult& a) {
  return a.claim_sequences ? rate_text(a.claims.false_claims, a.claims.claimed) : "–";
}
std::string missed_text(const AggregateResult& a) {
  return a.claim_sequences ? rate_text(a.claims.missed, a.claims.unclaimed) : "–";
}
std::string lt_text(const AggregateResult& a, double v) { return a.claim_sequences ? fixed(v) : "–"; }

/// The time per frame of an aggregate, ms (frame-weighted), or "–" without a timed frame.
std::string ms_text(const AggregateResult& a) { return a.timed_frames ? fixed(a.mean_ms, 2) : "–"; }

/// A per-sequence table of the claim measures: false-claim rate, missed rate, long-term F.
enum class ClaimColumn { false_claim, missed, lt_f };
std::string claim_cell(const SequenceResult* r, ClaimColumn c) {
  if (!r || !r->has_claims) return "–";
  switch (c) {
    case ClaimColumn::false_claim: return rate_text(r->claims.false_claims, r->claims.claimed);
    case ClaimColumn::missed: return rate_text(r->claims.missed, r->claims.unclaimed);
    case ClaimColumn::lt_f: return fixed(r->long_term_best.f);
  }
  return "–";
}

std::vector<double> range_of(std::size_t n, double step) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i) * step;
  return v;
}

const SequenceResult* find_result(const EvaluationSummary& s, const std::string& tracker, const std::string& seq) {
  for (const auto& r : s.per_sequence) {
    if (r.tracker == tracker && r.sequence == seq) return &r;
  }
  return nullptr;
}

/// ", 1 of 3 with results for kcf" when some tracker lacks results on some sequences (an interrupted or failed
/// run), so a mean is never read as over sequences it does not include; empty when every tracker has them all.
std::string sequences_note(const EvaluationSummary& s) {
  std::string note;
  for (const auto& a : s.overall) {
    if (a.sequences == s.sequences.size()) continue;
    note += (note.empty() ? "; " : ", ") + std::to_string(a.sequences) + " of " + std::to_string(s.sequences.size()) +
            " with results for " + a.tracker;
  }
  return note;
}

/// Every parameter of a result set, name → value, in declaration order (from its canonical JSON).
std::vector<std::pair<std::string, std::string>> all_params(const ResultSet& set) {
  std::vector<std::pair<std::string, std::string>> out;
  const json j = json::parse(set.params_json);
  for (const auto& [name, value] : j.at("params").items()) out.emplace_back(name, value.get<std::string>());
  return out;
}

/// "a=1, b=2" of a parameter list; "defaults" when empty.
std::string assignments_text(const std::vector<std::pair<std::string, std::string>>& values) {
  std::string text;
  for (const auto& [name, value] : values) text += (text.empty() ? "" : ", ") + name + "=" + value;
  return text.empty() ? "defaults" : text;
}

std::vector<std::pair<std::string, std::string>> overrides_of(const ResultSet& set) {
  return {set.overrides.begin(), set.overrides.end()};
}

/// The parameters whose values differ between the result sets of the same tracker (a sweep's axes), for `set`.
std::vector<std::pair<std::string, std::string>> varying_params(const EvaluationSummary& s, const ResultSet& set) {
  const auto mine = all_params(set);
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    for (const auto& other : s.sets) {
      if (other.tracker != set.tracker || other.key == set.key) continue;
      const auto theirs = all_params(other);
      if (i < theirs.size() && theirs[i] != mine[i]) {
        out.push_back(mine[i]);
        break;
      }
    }
  }
  return out;
}

/// The varying parameters of `set` as text; "–" for a tracker with one set (nothing varies).
std::string varying_text(const EvaluationSummary& s, const ResultSet& set) {
  const auto varying = varying_params(s, set);
  return varying.empty() ? "–" : assignments_text(varying);
}

/// True when some tracker has several result sets (a sweep): the report gets a table of the points.
bool has_sweep(const EvaluationSummary& s) {
  for (const auto& a : s.sets) {
    for (const auto& b : s.sets) {
      if (a.tracker == b.tracker && a.key != b.key) return true;
    }
  }
  return false;
}

const AggregateResult* overall_of(const EvaluationSummary& s, const std::string& label) {
  for (const auto& a : s.overall) {
    if (a.tracker == label) return &a;
  }
  return nullptr;
}

std::string result_folder(const ResultSet& set) {
  return "results/" + set.tracker + "/" + set.key;
}

}  // namespace

RunContext current_context(std::string command) {
  RunContext c;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  c.date = buf;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  c.machine = model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
  c.command = std::move(command);
  return c;
}

std::string summary_json(const EvaluationSummary& s, const RunContext& context) {
  json j;
  j["protocol"] = "OTB one-pass (OPE): success = IoU > t for t in 0..1 step 0.05, AUC = mean; precision = centre "
                  "error <= t px, reported at 20 px; normalized precision per TrackingNet; frames without a valid "
                  "ground-truth box are not scored; a frame without a result box counts as IoU 0, error inf; "
                  "overall accuracy figures are means over sequences; mean_ms_per_frame and p99_ms_per_frame are "
                  "over every frame after the first of every sequence (frame-weighted, lost frames included); fps "
                  "is the mean of per-sequence fps (kept for compatibility); result_lines counts result lines, "
                  "frames_scored the frames with a valid ground-truth box. Status (from each pair's _frames.csv, frames after the "
                  "first): a frame is claimed when the status is tracking or reacquired (OpenCV trackers: update() "
                  "returned true); frames without ground truth are left out of the rates; false_claim_rate = claimed "
                  "frames with IoU < 0.1 / claimed frames; missed_rate = unclaimed frames whose box (none: IoU 0) has "
                  "IoU >= 0.5 / unclaimed frames; lt_precision/lt_recall/lt_f: VOT long-term (Lukezic et al. 2018) "
                  "at the threshold lt_threshold over the scores that maximises F (a NaN score on a claimed frame = "
                  "1); overall: counts pooled over sequences, Pr(t) and Re(t) averaged over sequences at each t, then "
                  "F (long_term_curve)";
  j["date"] = context.date;
  j["machine"] = context.machine;
  j["command"] = context.command;
  j["trackers"] = s.trackers;
  j["sequences"] = s.sequences;
  json overall = json::object();
  for (const auto& a : s.overall) overall[a.tracker] = aggregate_json(a, true);
  j["overall"] = overall;
  json attributes = json::object();
  for (const auto& [attribute, list] : s.per_attribute) {
    json per = json::object();
    for (const auto& a : list) per[a.tracker] = aggregate_json(a);
    attributes[attribute] = per;
  }
  j["per_attribute"] = attributes;
  json per_sequence = json::array();
  for (const auto& r : s.per_sequence) {
    json one = {{"tracker", r.tracker},
                {"sequence", r.sequence},
                {"frames", r.frames},
                {"result_lines", r.frames},
                {"frames_scored", r.scores.frames_scored},
                {"auc", r.scores.auc},
                {"precision20", r.scores.precision20},
                {"normalized_precision", r.scores.normalised_precision_auc},
                {"mean_iou", r.scores.mean_iou},
                {"fps", r.fps},
                {"mean_update_ms", r.mean_update_ms}};
    add_claims_json(one, r.claims, r.long_term_best, r.has_claims);
    per_sequence.push_back(one);
  }
  j["per_sequence"] = per_sequence;
  j["missing"] = s.missing;
  j["failed"] = s.failed;
  json sets = json::array();
  for (const auto& set : s.sets) {
    json overrides = json::object(), params = json::object();
    for (const auto& [name, value] : set.overrides) overrides[name] = value;
    for (const auto& [name, value] : all_params(set)) params[name] = value;
    sets.push_back({{"label", set.label},
                    {"tracker", set.tracker},
                    {"key", set.key},
                    {"results", result_folder(set)},
                    {"overrides", overrides},
                    {"params", params}});
  }
  j["result_sets"] = sets;
  if (has_sweep(s)) {
    json points = json::array();
    for (const auto& set : s.sets) {
      json varying = json::object();
      for (const auto& [name, value] : varying_params(s, set)) varying[name] = value;
      const AggregateResult* a = overall_of(s, set.label);
      const bool scored = a && a->sequences;
      points.push_back({{"label", set.label},
                        {"key", set.key},
                        {"varying", varying},
                        {"sequences", a ? a->sequences : 0},
                        {"auc", scored ? json(a->auc) : json(nullptr)},
                        {"precision20", scored ? json(a->precision20) : json(nullptr)},
                        {"false_claim_rate", a && a->claim_sequences ? finite_or_null(a->claims.false_claim_rate())
                                                                     : json(nullptr)},
                        {"lt_f", a && a->claim_sequences ? json(a->long_term.best.f) : json(nullptr)},
                        {"mean_ms_per_frame", a && a->timed_frames ? json(a->mean_ms) : json(nullptr)}});
    }
    j["sweep"] = points;
  }
  return j.dump(2) + "\n";
}

std::string summary_markdown(const EvaluationSummary& s, const RunContext& context) {
  std::ostringstream md;
  md << "Measured " << context.date << " on " << context.machine << " with `" << context.command << "`.\n"
     << "OTB one-pass protocol; accuracy = mean over the sequences each tracker has results on (`sequences`; "
     << s.sequences.size() << " in the dataset" << sequences_note(s) << "). Speed: the tracker's "
     << "update time per frame over every frame after the first of every sequence (frame-weighted, lost frames "
     << "included), its mean and p99. Frames: result lines / frames scored (with a valid ground-truth box). "
     << "Status (frames after the first, with ground truth): *false-claim* = frames claimed (`tracking`/"
     << "`reacquired`) with IoU < 0.1, of the claimed frames; *missed* = unclaimed frames (`coasting`/`lost`) whose "
     << "box has IoU >= 0.5, of the unclaimed frames; counts pooled over the sequences. *LT Pr/Re/F*: VOT long-term "
     << "precision, recall and F (Lukežič et al. 2018) at the score threshold that maximises F; overall, Pr and Re "
     << "are averaged over the sequences at each threshold.\n\n";
  md << "| tracker | sequences | success AUC | precision@20 | norm. precision | mean IoU | false-claim | missed | "
     << "LT Pr | LT Re | LT F | ms/frame | p99 ms | frames (results / scored) |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::vector<const AggregateResult*> order;
  for (const auto& a : s.overall) order.push_back(&a);
  std::sort(order.begin(), order.end(), [](const auto* a, const auto* b) { return a->auc > b->auc; });
  for (const auto* a : order) {
    md << "| " << a->tracker << " | " << a->sequences << " | " << figure(*a, a->auc) << " | "
       << figure(*a, a->precision20) << " | " << figure(*a, a->normalised_precision) << " | "
       << figure(*a, a->mean_iou) << " | " << false_claim_text(*a) << " | " << missed_text(*a) << " | "
       << lt_text(*a, a->long_term.best.precision) << " | " << lt_text(*a, a->long_term.best.recall) << " | "
       << lt_text(*a, a->long_term.best.f) << " | " << ms_text(*a) << " | "
       << (a->timed_frames ? fixed(a->p99_ms, 2) : "–") << " | " << a->result_lines << " / " << a->frames_scored
       << " |\n";
  }
  const auto claim_table = [&](const char* title, ClaimColumn column) {
    md << "\n" << title << ":\n\n| sequence |";
    for (const auto& t : s.trackers) md << " " << t << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < s.trackers.size(); ++i) md << "---:|";
    md << "\n";
    for (const auto& seq : s.sequences) {
      md << "| " << seq << " |";
      for (const auto& t : s.trackers) md << " " << claim_cell(find_result(s, t, seq), column) << " |";
      md << "\n";
    }
  };
  md << "\nSuccess AUC per sequence:\n\n| sequence |";
  for (const auto& t : s.trackers) md << " " << t << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < s.trackers.size(); ++i) md << "---:|";
  md << "\n";
  for (const auto& seq : s.sequences) {
    md << "| " << seq << " |";
    double best = -1;
    for (const auto& t : s.trackers) {
      if (const auto* r = find_result(s, t, seq)) best = std::max(best, r->scores.auc);
    }
    for (const auto& t : s.trackers) {
      const auto* r = find_result(s, t, seq);
      if (!r) {
        md << " – |";
      } else if (r->scores.auc == best) {
        md << " **" << fixed(r->scores.auc) << "** |";
      } else {
        md << " " << fixed(r->scores.auc) << " |";
      }
    }
    md << "\n";
  }
  claim_table("False-claim rate per sequence (claimed frames with IoU < 0.1 / claimed frames)",
              ClaimColumn::false_claim);
  claim_table("Missed rate per sequence (unclaimed frames with IoU >= 0.5 / unclaimed frames)", ClaimColumn::missed);
  claim_table("Long-term F per sequence (over the sequence's own score thresholds)", ClaimColumn::lt_f);
  if (!s.per_attribute.empty()) {
    md << "\nSuccess AUC per attribute (number of sequences in brackets):\n\n| attribute |";
    for (const auto& t : s.trackers) md << " " << t << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < s.trackers.size(); ++i) md << "---:|";
    md << "\n";
    for (const auto& [attribute, list] : s.per_attribute) {
      md << "| " << attribute << " (" << attribute_sequences(list) << ") |";
      for (const auto& a : list) md << " " << figure(a, a.auc) << " |";
      md << "\n";
    }
  }
  if (!s.missing.empty()) {
    md << "\nMissing results (failed or not run): ";
    for (const auto& m : s.missing) md << m << " ";
    md << "\n";
  }
  if (!s.failed.empty()) {
    md << "\nFailed runs:\n\n";
    for (const auto& f : s.failed) md << "- " << f << "\n";
  }
  md << "\nParameter sets (each key names the full parameter set; every value is in summary.json and in "
     << "results/<tracker>/<key>/params.json):\n\n| tracker | key | parameters given (the rest are defaults) |\n"
     << "|---|---|---|\n";
  for (const auto& set : s.sets) {
    md << "| " << set.label << " | " << set.key << " | " << assignments_text(overrides_of(set)) << " |\n";
  }
  if (has_sweep(s)) {
    md << "\nSweep points:\n\n| tracker | key | parameters that vary | success AUC | precision@20 | false-claim | "
       << "LT F | ms/frame |\n|---|---|---|---:|---:|---:|---:|---:|\n";
    for (const auto& set : s.sets) {
      const AggregateResult* a = overall_of(s, set.label);
      md << "| " << set.label << " | " << set.key << " | " << varying_text(s, set) << " | "
         << (a ? figure(*a, a->auc) : "–") << " | " << (a ? figure(*a, a->precision20) : "–") << " | "
         << (a ? false_claim_text(*a) : "–") << " | " << (a ? lt_text(*a, a->long_term.best.f) : "–") << " | "
         << (a ? ms_text(*a) : "–") << " |\n";
    }
  }
  return md.str();
}

std::vector<fs::path> write_summary_plots(const EvaluationSummary& s, const fs::path& dir) {
  std::vector<fs::path> written;
  LineChart success{"Success plot (OPE)", "IoU threshold", "success rate", {{0, 1}}, {{0, 1}}};
  LineChart precision{"Precision plot (OPE)", "centre error threshold (px)", "precision", {{0, 50}}, {{0, 1}}};
  LineChart speed{"Speed vs accuracy",
                  "update time per frame, ms (frame-weighted mean, log scale; left is faster)",
                  "success AUC",
                  std::nullopt,
                  {{0, 1}},
                  true};
  LineChart long_term{"Long-term precision-recall (VOT-LT; F maximum in brackets)", "long-term recall",
                      "long-term precision", {{0, 1}}, {{0, 1}}};
  for (const auto& a : s.overall) {
    if (a.claim_sequences && !a.long_term.curve.empty()) {
      // A constant score (OpenCV's trackers) gives one point: a marker, not a line.
      Series curve{a.tracker + " [F " + fixed(a.long_term.best.f) + "]", {}, {},
                   a.long_term.curve.size() == 1 ? Series::Style::markers : Series::Style::lines_points};
      for (const auto& p : a.long_term.curve) {
        curve.x.push_back(p.recall);
        curve.y.push_back(p.precision);
      }
      long_term.series.push_back(std::move(curve));
    }
    if (!a.sequences) continue;  // no result: no curve (a row of zeros would read as a measured failure)
    const std::vector<double> sy(a.success.begin(), a.success.end());
    const std::vector<double> py(a.precision.begin(), a.precision.end());
    success.series.push_back({a.tracker + " [" + fixed(a.auc) + "]", range_of(kSuccessPoints, 0.05), sy});
    precision.series.push_back({a.tracker + " [" + fixed(a.precision20) + "]", range_of(kPrecisionPoints, 1.0), py});
    // A tracker without a timed frame or a scored sequence has no point (NaN: not drawn, not labelled).
    const double ms = a.timed_frames && a.sequences ? std::max(a.mean_ms, 1e-3) : NAN;
    speed.series.push_back({a.tracker, {ms}, {a.auc}, Series::Style::markers});
    speed.labels.push_back({a.tracker, ms, a.auc});
  }
  BarChart bars{"Success AUC per sequence", "success AUC", s.sequences, {}, {{0, 1}}};
  for (const auto& t : s.trackers) {
    std::vector<double> values;
    for (const auto& seq : s.sequences) {
      const auto* r = find_result(s, t, seq);
      values.push_back(r ? r->scores.auc : NAN);
    }
    bars.series.emplace_back(t, values);
  }
  // A chart without anything to draw (an evaluation interrupted before any pair finished) is not written.
  const auto drawable = [](const LineChart& c) {
    for (const auto& se : c.series) {
      for (std::size_t k = 0; k < se.x.size() && k < se.y.size(); ++k) {
        if (std::isfinite(se.x[k]) && std::isfinite(se.y[k])) return true;
      }
    }
    return false;
  };
  const auto line = [&](const LineChart& chart, const char* name) {
    if (!drawable(chart)) return;
    write_png(chart, dir / name);
    written.push_back(dir / name);
  };
  line(success, "success.png");
  line(precision, "precision.png");
  const bool any_bar = std::any_of(bars.series.begin(), bars.series.end(), [](const auto& se) {
    return std::any_of(se.second.begin(), se.second.end(), [](double v) { return std::isfinite(v); });
  });
  if (any_bar) {
    write_png(bars, dir / "auc_per_sequence.png");
    written.push_back(dir / "auc_per_sequence.png");
  }
  line(speed, "speed_vs_accuracy.png");
  line(long_term, "long_term_pr.png");
  return written;
}

RunFigures write_run_figures(const fs::path& run_csv, const fs::path& baseline_csv, const BoxSequence& truth,
                             const std::string& sequence, const std::string& tracker, const std::string& baseline,
                             const fs::path& dir) {
  RunFigures f{sequence, tracker, baseline};
  const auto rows = read_track_csv(run_csv);
  std::vector<double> frame, x, y, gx, gy, gframe, ex, ey, ed, eframe, px, py, ms, mframe;
  for (const auto& r : rows) {
    const double k = static_cast<double>(r.frame);
    const Point c = r.box ? r.box->centre() : kNoPoint;
    frame.push_back(k);
    x.push_back(c.x);
    y.push_back(c.y);
    if (r.frame >= 1 && r.frame <= truth.size() && truth[r.frame - 1]) {
      gframe.push_back(k);
      gx.push_back(truth[r.frame - 1]->centre().x);
      gy.push_back(truth[r.frame - 1]->centre().y);
    }
    // A lost frame's prediction is an extrapolation the tracker does not act on (it runs far out of the frame):
    // left out of the prediction error and the path.
    if (r.status != Status::lost && is_finite(r.predicted) && is_finite(r.measured)) {
      eframe.push_back(k);
      ex.push_back(std::abs(r.predicted.x - r.measured.x));
      ey.push_back(std::abs(r.predicted.y - r.measured.y));
      ed.push_back(distance(r.predicted, r.measured));
      px.push_back(r.predicted.x);
      py.push_back(r.predicted.y);
    }
    if (r.frame > 1) {
      mframe.push_back(k);
      ms.push_back(r.update_ms);
    }
  }
  auto stats = [](const std::vector<double>& v, double& max, double& mean) {
    max = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    mean = v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  stats(ex, f.max_err_x, f.mean_err_x);
  stats(ey, f.max_err_y, f.mean_err_y);
  stats(ed, f.max_err_d, f.mean_err_d);
  f.predicted_frames = ed.size();
  double unused = 0;
  stats(ms, unused, f.mean_ms);

  const std::string tag = tracker + " on " + sequence;
  LineChart cx{"Centroid x (Cai et al. Fig. 8a): " + tag, "frame", "x (px)"};
  cx.series = {{tracker, frame, x}, {"ground truth", gframe, gx}};
  LineChart cy{"Centroid y (Cai et al. Fig. 8b): " + tag, "frame", "y (px)"};
  cy.series = {{tracker, frame, y}, {"ground truth", gframe, gy}};
  LineChart err{"Prediction error per frame (Cai et al. Fig. 10): " + tag, "frame", "|predicted - matched| (px)"};
  err.series = {{"x", eframe, ex}, {"y", eframe, ey}, {"distance", eframe, ed}};
  LineChart path{"Real vs predicted path (Cai et al. Fig. 11): " + tag, "x (px)", "y (px)"};
  path.series = {{"ground truth", gx, gy}, {"predicted", px, py, Series::Style::points}};
  std::error_code ec;
  const bool has_baseline = baseline != tracker && fs::exists(baseline_csv, ec);
  LineChart time{"Time per frame (Cai et al. Fig. 12): " + tracker + (has_baseline ? " vs " + baseline : "") +
                     " on " + sequence,
                 "frame", "update time (ms)"};
  time.series = {{tracker, mframe, ms}};
  if (has_baseline) {
    std::vector<double> bframe, bms;
    for (const auto& r : read_track_csv(baseline_csv)) {
      if (r.frame > 1) {
        bframe.push_back(static_cast<double>(r.frame));
        bms.push_back(r.update_ms);
      }
    }
    double baseline_mean = 0;
    stats(bms, unused, baseline_mean);
    f.baseline_mean_ms = baseline_mean;
    time.series.push_back({baseline, bframe, bms});
  }
  const std::string stem = "run_" + tracker + "_" + sequence;
  // A tracker without predictions (tm, OpenCV's) gets no prediction figures rather than empty panels.
  std::vector<std::pair<const LineChart*, std::string>> charts = {{&cx, "_centroid_x.png"}, {&cy, "_centroid_y.png"}};
  if (f.predicted_frames > 0) {
    charts.emplace_back(&err, "_prediction_error.png");
    charts.emplace_back(&path, "_path.png");
  }
  charts.emplace_back(&time, "_time.png");
  for (const auto& [chart, suffix] : charts) {
    const fs::path png = dir / (stem + suffix);
    write_png(*chart, png);
    f.pngs.push_back(png);
  }
  return f;
}

std::string summary_html(const EvaluationSummary& s, const RunContext& context, const std::vector<fs::path>& plots,
                         const std::optional<RunFigures>& figures) {
  auto image = [](const fs::path& png) {
    std::error_code ec;
    if (!fs::exists(png, ec)) return std::string("<p>(missing plot " + html_escape(png.filename().string()) + ")</p>");
    return "<img alt=\"" + html_escape(png.filename().string()) + "\" src=\"data:image/png;base64," +
           base64(read_text_file(png)) + "\">";
  };
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>tmtrack evaluation</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1250px;margin:2em auto;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}"
    << "th:first-child,td:first-child{text-align:left}img{max-width:100%;display:block;margin:1em 0}"
    << ".best{font-weight:bold;background:#eef7ee}</style></head><body>\n"
    << "<h1>tmtrack evaluation</h1>\n<p>Measured " << html_escape(context.date) << " on "
    << html_escape(context.machine) << ".<br>Command: <code>" << html_escape(context.command) << "</code><br>"
    << "Protocol: OTB one-pass; success AUC over IoU thresholds 0..1 step 0.05 (IoU strictly above), precision at 20 "
    << "px; overall figures are means over the sequences each tracker has results on (column <i>sequences</i>; "
    << s.sequences.size() << " in the dataset" << html_escape(sequences_note(s)) << "). Speed: update time per "
    << "frame over every frame after the first (frame-weighted, lost frames included).<br>"
    << "Status (frames after the first, with ground truth; counts pooled over the sequences): <i>false-claim</i> = "
    << "frames claimed (<code>tracking</code>/<code>reacquired</code>; OpenCV trackers: <code>update()</code> true) "
    << "with IoU &lt; 0.1, of the claimed frames; <i>missed</i> = unclaimed frames (<code>coasting</code>/"
    << "<code>lost</code>) whose box has IoU &ge; 0.5, of the unclaimed frames; <i>LT Pr/Re/F</i> = VOT long-term "
    << "precision, recall and F (Lukežič et al. 2018) at the score threshold that maximises F, Pr and Re averaged "
    << "over the sequences at each threshold.</p>\n";
  h << "<h2>Overall</h2>\n<table id=\"overall\"><tr><th>tracker</th><th>sequences</th><th>success AUC</th>"
    << "<th>precision@20</th><th>norm. precision</th><th>mean IoU</th><th>false-claim</th><th>missed</th>"
    << "<th>LT Pr</th><th>LT Re</th><th>LT F</th><th>ms/frame</th><th>p99 ms</th></tr>\n";
  double best_auc = 0;
  for (const auto& a : s.overall) best_auc = std::max(best_auc, a.auc);
  for (const auto& a : s.overall) {
    h << "<tr" << (a.sequences && a.auc == best_auc ? " class=\"best\"" : "") << "><td>" << html_escape(a.tracker)
      << "</td><td>" << a.sequences << "</td><td>" << figure(a, a.auc) << "</td><td>" << figure(a, a.precision20)
      << "</td><td>" << figure(a, a.normalised_precision) << "</td><td>" << figure(a, a.mean_iou) << "</td><td>"
      << false_claim_text(a) << "</td><td>" << missed_text(a) << "</td><td>"
      << lt_text(a, a.long_term.best.precision) << "</td><td>" << lt_text(a, a.long_term.best.recall)
      << "</td><td>" << lt_text(a, a.long_term.best.f) << "</td><td>" << ms_text(a) << "</td><td>"
      << (a.timed_frames ? fixed(a.p99_ms, 2) : "–") << "</td></tr>\n";
  }
  h << "</table>\n";
  if (has_sweep(s)) {
    h << "<h2>Sweep</h2>\n<table id=\"sweep\"><tr><th>tracker</th><th>key</th><th>parameters that vary</th>"
      << "<th>success AUC</th><th>precision@20</th><th>false-claim</th><th>LT F</th><th>ms/frame</th></tr>\n";
    for (const auto& set : s.sets) {
      const AggregateResult* a = overall_of(s, set.label);
      h << "<tr><td>" << html_escape(set.label) << "</td><td>" << set.key << "</td><td>"
        << html_escape(varying_text(s, set)) << "</td><td>" << (a ? figure(*a, a->auc) : "–")
        << "</td><td>" << (a ? figure(*a, a->precision20) : "–") << "</td><td>" << (a ? false_claim_text(*a) : "–")
        << "</td><td>" << (a ? lt_text(*a, a->long_term.best.f) : "–") << "</td><td>" << (a ? ms_text(*a) : "–")
        << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "<h2>Parameter sets</h2>\n<p>Results are keyed by the tracker's full parameter set (defaults and "
    << "overrides); each key's folder holds its <code>params.json</code>.</p>\n<table id=\"parameter-sets\">"
    << "<tr><th>tracker</th><th>key</th><th>results</th><th>parameters given</th><th>every parameter</th></tr>\n";
  for (const auto& set : s.sets) {
    h << "<tr><td>" << html_escape(set.label) << "</td><td>" << set.key << "</td><td><code>"
      << html_escape(result_folder(set)) << "</code></td><td>" << html_escape(assignments_text(overrides_of(set)))
      << "</td><td style=\"text-align:left\"><details><summary>" << all_params(set).size() << " parameters</summary>"
      << html_escape(assignments_text(all_params(set))) << "</details></td></tr>\n";
  }
  h << "</table>\n";
  if (!s.failed.empty()) {
    h << "<h2>Failed runs</h2>\n<ul id=\"failed\">";
    for (const auto& f : s.failed) h << "<li>" << html_escape(f) << "</li>";
    h << "</ul>\n";
  }
  h << "<h2>Plots</h2>\n";
  for (const auto& p : plots) h << image(p) << "\n";
  h << "<h2>Per sequence (success AUC)</h2>\n<table id=\"per-sequence\"><tr><th>sequence</th>";
  for (const auto& t : s.trackers) h << "<th>" << html_escape(t) << "</th>";
  h << "</tr>\n";
  for (const auto& seq : s.sequences) {
    h << "<tr><td>" << html_escape(seq) << "</td>";
    for (const auto& t : s.trackers) {
      const auto* r = find_result(s, t, seq);
      h << "<td>" << (r ? fixed(r->scores.auc) : "–") << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  const auto claim_table = [&](const char* id, const char* title, ClaimColumn column) {
    h << "<h2>" << title << "</h2>\n<table id=\"" << id << "\"><tr><th>sequence</th>";
    for (const auto& t : s.trackers) h << "<th>" << html_escape(t) << "</th>";
    h << "</tr>\n";
    for (const auto& seq : s.sequences) {
      h << "<tr><td>" << html_escape(seq) << "</td>";
      for (const auto& t : s.trackers) h << "<td>" << claim_cell(find_result(s, t, seq), column) << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n";
  };
  claim_table("per-sequence-false-claim", "Per sequence (false-claim rate: claimed frames with IoU &lt; 0.1)",
              ClaimColumn::false_claim);
  claim_table("per-sequence-missed", "Per sequence (missed rate: unclaimed frames with IoU &ge; 0.5)",
              ClaimColumn::missed);
  claim_table("per-sequence-lt-f", "Per sequence (long-term F)", ClaimColumn::lt_f);
  if (!s.per_attribute.empty()) {
    h << "<h2>Per attribute (success AUC)</h2>\n<table id=\"per-attribute\"><tr><th>attribute</th>";
    for (const auto& t : s.trackers) h << "<th>" << html_escape(t) << "</th>";
    h << "</tr>\n";
    for (const auto& [attribute, list] : s.per_attribute) {
      h << "<tr><td>" << html_escape(attribute) << " (" << attribute_sequences(list) << ")</td>";
      for (const auto& a : list) h << "<td>" << figure(a, a.auc) << "</td>";
      h << "</tr>\n";
    }
    h << "</table>\n";
  }
  if (figures) {
    h << "<h2>Paper-style figures: " << html_escape(figures->tracker) << " on " << html_escape(figures->sequence)
      << "</h2>\n<p>";
    if (figures->predicted_frames > 0) {
      h << "Prediction error over " << figures->predicted_frames << " predicted frames (lost frames left out): x max "
        << fixed(figures->max_err_x, 2) << " px, mean " << fixed(figures->mean_err_x, 2) << " px; y max "
        << fixed(figures->max_err_y, 2) << " px, mean " << fixed(figures->mean_err_y, 2) << " px; distance max "
        << fixed(figures->max_err_d, 2) << " px, mean " << fixed(figures->mean_err_d, 2) << " px. ";
    } else {
      h << html_escape(figures->tracker) << " makes no predictions: no prediction figures. ";
    }
    h << "Mean update time " << fixed(figures->mean_ms, 2) << " ms (" << html_escape(figures->tracker) << ")";
    if (figures->baseline_mean_ms) {
      h << " vs " << fixed(*figures->baseline_mean_ms, 2) << " ms (" << html_escape(figures->baseline) << ")";
    } else if (figures->baseline != figures->tracker) {
      h << " (" << html_escape(figures->baseline) << " was not run on this sequence: no comparison)";
    }
    h << ".</p>\n";
    for (const auto& p : figures->pngs) h << image(p) << "\n";
  }
  // A render check a headless browser (and the test suite) can read: how many plots decoded to a real image.
  h << "<p id=\"render-check\">plots not checked</p>\n<script>window.addEventListener('load', function () {"
    << "var imgs = document.images, ok = 0; for (var i = 0; i < imgs.length; i++) { if (imgs[i].complete && "
    << "imgs[i].naturalWidth > 0) ok++; } document.getElementById('render-check').textContent = ok + ' of ' + "
    << "imgs.length + ' plots rendered'; });</script>\n";
  h << "</body></html>\n";
  return h.str();
}

}  // namespace tmtrack
