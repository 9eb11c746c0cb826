// The Python module `tmtrack`: the trackers shaped like cv2's (create, init, update), their parameters with
// descriptions, sequences, metrics, bearing angles, the PD controller and the synthetic scenes.
//
// Frames are numpy uint8 arrays as cv2 gives them (H×W×3 BGR or H×W grey). A frame whose pixels are packed along
// each row (any C-contiguous array, and row slices of one) is wrapped without a copy; any other layout is copied
// into a contiguous array first. Errors are `tmtrack::Error`s turned into Python exceptions by kind
// (invalid_value → ValueError, unknown_name → KeyError, other → RuntimeError), the message unchanged.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/sections.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/servo/pd_controller.hpp"
#include "tmtrack/sim/scene_source.hpp"
#include "tmtrack/sim/scenes.hpp"
#include "tmtrack/track/dtm.hpp"
#include "tmtrack/track/tracker.hpp"
#include "tmtrack/version.hpp"

namespace py = pybind11;

namespace tmtrack::python {
namespace {

using BoxTuple = std::tuple<double, double, double, double>;

[[noreturn]] void value_error(const std::string& message) {
  throw Error(message, ErrorKind::invalid_value);
}

/// A numpy frame as a cv::Mat header over the same pixels, and the array that owns them.
struct FrameView {
  py::array array;  ///< keeps the pixels alive (the caller's array, or a contiguous copy of it)
  cv::Mat mat;
};

/// Wraps `object` (a numpy uint8 array, H×W, H×W×1 or H×W×3) as a cv::Mat. Throws ValueError naming what is wrong.
FrameView frame_view(const py::handle& object, std::string_view what) {
  if (!py::isinstance<py::array>(object)) {
    const std::string type = py::str(py::type::handle_of(object).attr("__name__"));
    value_error(std::string(what) +
                ": the frame must be a numpy uint8 array (H×W grey or H×W×3 BGR, as cv2 gives), got " + type);
  }
  auto array = py::reinterpret_borrow<py::array>(object);
  if (array.dtype().kind() != 'u' || array.dtype().itemsize() != 1) {
    value_error(std::string(what) + ": the frame must be a numpy uint8 array (H×W grey or H×W×3 BGR), got dtype " +
                std::string(py::str(array.dtype())) + "; convert it with frame.astype(numpy.uint8) if that is meant");
  }
  const auto ndim = array.ndim();
  const bool grey = ndim == 2 || (ndim == 3 && array.shape(2) == 1);
  const bool bgr = ndim == 3 && array.shape(2) == 3;
  if (!grey && !bgr) {
    std::string shape;
    for (py::ssize_t i = 0; i < ndim; ++i) shape += (i ? "x" : "") + std::to_string(array.shape(i));
    value_error(std::string(what) + ": the frame must be H×W (grey) or H×W×3 (BGR), got shape " +
                (shape.empty() ? "()" : shape));
  }
  if (array.shape(0) == 0 || array.shape(1) == 0) value_error(std::string(what) + ": the frame is empty");
  const int channels = bgr ? 3 : 1;
  const bool packed_rows = array.strides(1) == channels && (ndim == 2 || array.strides(2) == 1) &&
                           array.strides(0) >= array.shape(1) * channels;
  if (!packed_rows) {
    array = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(array);
    if (!array) throw py::error_already_set();
  }
  const int rows = static_cast<int>(array.shape(0));
  const int cols = static_cast<int>(array.shape(1));
  const auto step = static_cast<std::size_t>(array.strides(0));
  // The trackers only read the frame: the const_cast lets a read-only array (a broadcast, a frombuffer view) be
  // wrapped too.
  cv::Mat mat(rows, cols, CV_8UC(channels), const_cast<void*>(array.data()), step);
  return {std::move(array), mat};
}

/// A cv::Mat as a numpy array sharing its pixels (the array keeps a reference to them).
py::array to_numpy(const cv::Mat& image) {
  if (image.empty()) return py::array_t<std::uint8_t>(std::vector<py::ssize_t>{0, 0});
  if (image.depth() != CV_8U) throw Error("internal: only 8-bit images are returned to Python");
  auto* owner = new cv::Mat(image);  // shares the buffer; freed with the array
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const auto elem = static_cast<py::ssize_t>(image.elemSize1());
  std::vector<py::ssize_t> shape{image.rows, image.cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(image.step[0]), static_cast<py::ssize_t>(image.elemSize())};
  if (image.channels() > 1) {
    shape.push_back(image.channels());
    strides.push_back(elem);
  }
  return py::array(py::dtype::of<std::uint8_t>(), shape, strides, owner->data, free_when_done);
}

Box to_box(const py::handle& object, std::string_view what) {
  std::vector<double> v;
  try {
    v = object.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    value_error(std::string(what) + ": a box is (x, y, width, height) in 0-based pixels, got " +
                std::string(py::repr(object)));
  }
  if (v.size() != 4) {
    value_error(std::string(what) + ": a box is (x, y, width, height) in 0-based pixels, got " +
                std::to_string(v.size()) + " values");
  }
  return {v[0], v[1], v[2], v[3]};
}

std::optional<BoxTuple> to_tuple(const std::optional<Box>& b) {
  if (!b) return std::nullopt;
  return BoxTuple{b->x, b->y, b->width, b->height};
}

py::object point_or_none(const Point& p) {
  if (!is_finite(p)) return py::none();
  return py::make_tuple(p.x, p.y);
}

std::string format_double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::to_string(v);
}

/// A `params={...}` dict as the text map `apply_params` parses: bools as true/false, numbers exactly.
ParamMap to_param_map(const std::optional<py::dict>& params) {
  ParamMap map;
  if (!params) return map;
  for (const auto& [key, item] : *params) {
    if (!py::isinstance<py::str>(key)) {
      value_error("parameter names must be strings, got " + std::string(py::repr(key)));
    }
    const auto name = key.cast<std::string>();
    // numpy scalars (numpy.int64, numpy.bool_, ...) as the Python value they hold
    const bool numpy_scalar = py::hasattr(item, "dtype") && py::hasattr(item, "item");
    const py::object value = numpy_scalar ? item.attr("item")() : py::reinterpret_borrow<py::object>(item);
    if (py::isinstance<py::bool_>(value)) {
      map[name] = value.cast<bool>() ? "true" : "false";
    } else if (py::isinstance<py::int_>(value)) {
      map[name] = std::string(py::str(value));
    } else if (py::isinstance<py::float_>(value)) {
      map[name] = format_double(value.cast<double>());
    } else if (py::isinstance<py::str>(value)) {
      map[name] = value.cast<std::string>();
    } else {
      value_error("parameter " + name + ": expected a bool, int, float or str, got " + std::string(py::repr(value)));
    }
  }
  return map;
}

/// A parameter's text value as the Python value of its kind.
py::object typed_value(const ParamEntry& e) {
  if (e.kind == "bool") return py::bool_(e.value == "true");
  if (e.kind == "integer") return py::int_(std::stoll(e.value));
  if (e.kind == "number") return py::float_(std::stod(e.value));
  return py::str(e.value);
}

py::list field_list(const std::vector<ParamEntry>& entries) {
  py::list out;
  for (const ParamEntry& e : entries) {
    py::dict d;
    d["name"] = e.name;
    d["default"] = typed_value(e);
    d["kind"] = e.choices.empty() ? e.kind : std::string("choice");
    d["meaning"] = e.meaning;
    d["unit"] = e.unit;
    d["range"] = e.range;
    d["choices"] = e.choices;
    out.append(d);
  }
  return out;
}

/// One update's result: the fields of `TrackResult` and of the CLI's per-frame CSV.
struct PyResult {
  TrackResult r;

  [[nodiscard]] double dis() const {
    return is_finite(r.predicted) && is_finite(r.measured) ? distance(r.predicted, r.measured) : std::nan("");
  }
  [[nodiscard]] std::string repr() const {
    std::string box = "None";
    if (r.box) {
      box = "(" + format_double(r.box->x) + ", " + format_double(r.box->y) + ", " + format_double(r.box->width) + ", " +
            format_double(r.box->height) + ")";
    }
    return "tmtrack.Result(status='" + std::string(to_string(r.status)) + "', box=" + box +
           ", score=" + format_double(r.score) + ", update_ms=" + format_double(r.update_ms) + ")";
  }
};

/// A tracker for Python: one C++ tracker and a lock, so that two threads (the GIL is released during update)
/// never run it at once.
class PyTracker {
 public:
  PyTracker(const std::string& name, const std::optional<py::dict>& params)
      : tracker_(create_tracker(name, to_param_map(params))) {}

  void init(const py::handle& frame, const py::handle& box) {
    const Box b = to_box(box, "init");
    FrameView view = frame_view(frame, "init");
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    tracker_->init(view.mat, b);
  }

  PyResult update(const py::handle& frame) {
    FrameView view = frame_view(frame, "update");
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return {tracker_->update(view.mat)};
  }

  [[nodiscard]] std::string name() const { return std::string(tracker_->name()); }
  /// `dtm`'s thresholds for the next frame (DtmThresholds), None for the other trackers.
  [[nodiscard]] py::object thresholds() {
    std::lock_guard lock(mutex_);
    const auto* dtm = dynamic_cast<const DtmTracker*>(tracker_.get());
    if (!dtm) return py::none();
    const DtmThresholds t = dtm->thresholds();
    py::dict d;
    d["typical"] = t.typical;
    d["reacquire"] = t.reacquire;
    d["lost"] = t.lost;
    d["level"] = t.level;
    d["spread"] = t.spread;
    d["measured_spread"] = t.measured_spread;
    d["first_frame"] = t.first_frame;
    d["occlusion"] = t.occlusion;
    d["update"] = t.update;
    d["distance"] = t.distance;
    d["coarse_step"] = t.coarse_step;
    return d;
  }
  [[nodiscard]] py::dict params() const {
    py::dict d;
    for (const ParamEntry& e : tracker_->params()) d[py::str(e.name)] = typed_value(e);
    return d;
  }

 private:
  std::unique_ptr<Tracker> tracker_;
  std::mutex mutex_;
};

/// tmtrack.DamagedFrameWarning (a RuntimeWarning), created when the module is.
PyObject* damaged_frame_warning = nullptr;

/// A sequence for Python: iterating yields frames as numpy arrays (sharing the decoded image). A frame that cannot
/// be decoded (unreadable, truncated or damaged) is left out with a DamagedFrameWarning naming it, and the sequence
/// goes on, as `tmtrack track` warns and goes on; `index` says where the last frame returned stands in the sequence.
class PySequence {
 public:
  explicit PySequence(const std::string& source)
      : seq_(is_scene_spec(source) ? open_scene_spec(source) : open_sequence(source)) {}

  py::object read() {
    for (;;) {
      std::optional<Frame> f;
      {
        py::gil_scoped_release release;
        std::lock_guard lock(mutex_);
        f = seq_.frames->next();
      }
      if (!f) return py::none();
      if (!f->image.empty()) {
        index_ = f->index;
        return to_numpy(f->image);
      }
      const std::string message = "frame " + std::to_string(f->index + 1) + " (" + f->name + "): " + f->error +
                                  "; left out, the sequence goes on";
      // An error when the warnings filter makes it one (warnings.simplefilter("error", DamagedFrameWarning)).
      if (PyErr_WarnEx(damaged_frame_warning, message.c_str(), 1) != 0) throw py::error_already_set();
    }
  }
  py::object next() {
    py::object frame = read();
    if (frame.is_none()) throw py::stop_iteration();
    return frame;
  }

  [[nodiscard]] const Sequence& sequence() const { return seq_; }
  [[nodiscard]] std::optional<std::size_t> index() const { return index_; }

 private:
  Sequence seq_;
  std::mutex mutex_;
  std::optional<std::size_t> index_;
};

std::string_view kind_name(SourceKind k) {
  switch (k) {
    case SourceKind::otb_folder: return "otb_folder";
    case SourceKind::image_folder: return "image_folder";
    case SourceKind::video_file: return "video";
    case SourceKind::camera: return "camera";
    case SourceKind::synthetic: return "synthetic";
    case SourceKind::stream: return "stream";
  }
  return "unknown";
}

std::vector<std::optional<Box>> to_boxes(const py::handle& list, std::string_view what) {
  std::vector<std::optional<Box>> out;
  for (const auto& item : list) {
    if (item.is_none()) {
      out.emplace_back(std::nullopt);
    } else {
      out.emplace_back(to_box(item, what));
    }
  }
  return out;
}

template <class P>
P configured(const std::optional<py::dict>& params, std::string_view section) {
  P p;
  apply_params(p, to_param_map(params), section);
  p.validate();
  return p;
}

}  // namespace
}  // namespace tmtrack::python

PYBIND11_MODULE(tmtrack, m) {
  using namespace tmtrack;
  using namespace tmtrack::python;
  m.doc() =
      "tmtrack: template-matching trackers (dtm, rtm, tm) and OpenCV's (kcf, csrt, ...), shaped like cv2's:\n"
      "t = tmtrack.create('rtm'); t.init(frame, (x, y, w, h)); r = t.update(frame) -> r.box, r.status, r.score.\n"
      "Frames are numpy uint8 arrays, H×W grey or H×W×3 BGR. Boxes are (x, y, width, height), 0-based pixels.";
  m.attr("__version__") = kVersion;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      switch (e.kind()) {
        case ErrorKind::invalid_value: PyErr_SetString(PyExc_ValueError, e.what()); return;
        case ErrorKind::unknown_name: PyErr_SetString(PyExc_KeyError, e.what()); return;
        case ErrorKind::other: PyErr_SetString(PyExc_RuntimeError, e.what()); return;
      }
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<PyResult>(m, "Result", "What a tracker says about one frame (the fields of the CLI's per-frame CSV).")
      .def_property_readonly(
          "box", [](const PyResult& r) { return to_tuple(r.r.box); },
          "(x, y, width, height), 0-based pixels; None when the tracker reports no position")
      .def_property_readonly(
          "ok", [](const PyResult& r) { return r.r.box.has_value() && r.r.status != Status::lost; },
          "True when there is a box and the status is not 'lost' (cv2's bool)")
      .def_property_readonly(
          "status", [](const PyResult& r) { return std::string(to_string(r.r.status)); },
          "'tracking', 'coasting', 'lost' or 'reacquired'")
      .def_property_readonly(
          "score", [](const PyResult& r) { return r.r.score; }, "confidence in [0, 1]; NaN when the tracker has none")
      .def_property_readonly(
          "update_ms", [](const PyResult& r) { return r.r.update_ms; }, "time of the C++ update, milliseconds")
      .def_property_readonly(
          "centre", [](const PyResult& r) { return point_or_none(r.r.centre()); }, "(cx, cy) of the box, or None")
      .def_property_readonly(
          "predicted", [](const PyResult& r) { return point_or_none(r.r.predicted); },
          "centre predicted before matching, or None")
      .def_property_readonly(
          "measured", [](const PyResult& r) { return point_or_none(r.r.measured); },
          "best-match centre before any decision to coast, or None")
      .def_property_readonly(
          "velocity", [](const PyResult& r) { return point_or_none(r.r.velocity); },
          "velocity estimate, pixels per frame, or None")
      .def_property_readonly(
          "cost", [](const PyResult& r) { return r.r.cost; }, "raw matching cost or similarity (NaN when not exposed)")
      .def_property_readonly("dis", &PyResult::dis, "distance predicted–measured, pixels (Cai et al. 2015, 2.4)")
      .def_property_readonly(
          "template_updated", [](const PyResult& r) { return r.r.template_updated; },
          "True when the template changed in this frame")
      .def("__repr__", &PyResult::repr);

  py::class_<PyTracker>(m, "Tracker", "A single-target tracker. Create with tmtrack.create(name, params={...}).")
      .def("init", &PyTracker::init, py::arg("frame"), py::arg("box"),
           "Starts the track on frame at box (x, y, width, height), 0-based pixels.")
      .def("update", &PyTracker::update, py::arg("frame"),
           "Tracks into the next frame (same size as init's) and returns a Result. Releases the GIL.")
      .def_property_readonly("name", &PyTracker::name)
      .def("params", &PyTracker::params, "The parameters in use, name -> value.")
      .def("thresholds", &PyTracker::thresholds,
           "dtm: the decision thresholds for the next frame (typical, reacquire, lost = level + 2, 3, 6 x spread; "
           "measured_spread: the spread before its floors, NaN until 5 frames; the paper's occlusion, update, "
           "distance, coarse_step). None for the other trackers.")
      .def("__repr__", [](const PyTracker& t) { return "tmtrack.Tracker('" + t.name() + "')"; });

  m.def(
      "create",
      [](const std::string& name, const std::optional<py::dict>& params) {
        return std::make_unique<PyTracker>(name, params);
      },
      py::arg("name"), py::arg("params") = py::none(),
      "The tracker called name (see trackers()) with params overriding its defaults (see params(name)). "
      "KeyError for an unknown tracker or field, ValueError for a bad value.");
  m.def(
      "trackers",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& t : available_trackers()) out.emplace_back(t.name, t.description);
        return out;
      },
      "Every tracker as (name, description).");
  m.def(
      "sections",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& s : param_sections()) out.emplace_back(s.name, s.description);
        return out;
      },
      "Every parameter section (trackers, detector, servo, pd, rover, follow, avoid, scenes, camera).");
  m.def(
      "params",
      [](const std::string& section, const std::optional<py::dict>& overrides) {
        return field_list(section_params(section, to_param_map(overrides)));
      },
      py::arg("section"), py::arg("overrides") = py::none(),
      "The fields of a parameter section (see sections()) with their defaults, or the values after overrides "
      "(validated): dicts with name, default, kind, meaning, unit, range and choices.");

  damaged_frame_warning = PyErr_NewExceptionWithDoc(
      "tmtrack.DamagedFrameWarning",
      "A frame of a sequence could not be decoded (unreadable, truncated or damaged file) and was left out.",
      PyExc_RuntimeWarning, nullptr);
  if (damaged_frame_warning == nullptr) throw py::error_already_set();
  m.attr("DamagedFrameWarning") = py::handle(damaged_frame_warning);

  py::class_<PySequence>(m, "Sequence",
                         "Frames of an OTB folder, an image folder, a video file or a synth: scene; iterate for "
                         "numpy frames. A frame that cannot be decoded is left out with a DamagedFrameWarning "
                         "(warnings.simplefilter('error', tmtrack.DamagedFrameWarning) makes it stop the loop).")
      .def(py::init<const std::string&>(), py::arg("source"))
      .def_property_readonly("name", [](const PySequence& s) { return s.sequence().name; })
      .def_property_readonly("kind", [](const PySequence& s) { return std::string(kind_name(s.sequence().kind)); })
      .def_property_readonly("fps", [](const PySequence& s) { return s.sequence().fps; })
      .def_property_readonly("frame_count", [](const PySequence& s) { return s.sequence().frames->frame_count(); })
      .def_property_readonly("attributes", [](const PySequence& s) { return s.sequence().attributes; })
      .def_property_readonly(
          "groundtruth",
          [](const PySequence& s) {
            std::vector<std::optional<BoxTuple>> out;
            for (const auto& b : s.sequence().groundtruth) out.push_back(to_tuple(b));
            return out;
          },
          "0-based boxes (None where the truth has none); empty when the source has none")
      .def_property_readonly(
          "index", &PySequence::index,
          "0-based position in the sequence (and in groundtruth) of the last frame returned, None before the first: "
          "the frames after a damaged one, which is left out, keep their own positions")
      .def("read", &PySequence::read,
           "The next frame, or None at the end; a frame that cannot be decoded is left out with a "
           "DamagedFrameWarning naming it.")
      .def("__iter__", [](PySequence& s) -> PySequence& { return s; })
      .def("__next__", &PySequence::next);
  m.def(
      "open_sequence", [](const std::string& source) { return std::make_unique<PySequence>(source); },
      py::arg("source"), "Opens an OTB folder, an image folder, a video file or a synth:SCENE?... source.");

  m.def(
      "result_key",
      [](const std::string& tracker, const std::optional<py::dict>& params) {
        return make_result_set(tracker, to_param_map(params)).key;
      },
      py::arg("tracker"), py::arg("params") = py::none(),
      "The key of tracker's results with params overriding its defaults: 12 hex digits of FNV-1a 64 of its full "
      "parameter set, the folder results/<tracker>/<key> of `tmtrack eval`.");
  m.def(
      "eval_task",
      [](const std::string& sequence_dir, const std::string& sequence, const std::string& tracker,
         const std::optional<py::dict>& params, const std::string& out_dir, const std::string& expected_key) {
        const ResultSet set = make_result_set(tracker, to_param_map(params));
        if (!expected_key.empty() && set.key != expected_key) {
          value_error("eval_task: " + tracker + " with these parameters has the key " + set.key + " here, not " +
                      expected_key +
                      " (this tmtrack build resolves other defaults than the caller's: run the same "
                      "build on every machine)");
        }
        const DatasetSequence seq{sequence, sequence_dir, {}};
        py::gil_scoped_release release;  // the run is C++ alone; a Dask worker keeps its heartbeat meanwhile
        run_result_task(seq, set, out_dir);
        return set.key;
      },
      py::arg("sequence_dir"), py::arg("sequence"), py::arg("tracker"), py::arg("params"), py::arg("out_dir"),
      py::arg("expected_key") = "",
      "Runs tracker (params overriding its defaults) on the OTB folder sequence_dir and writes its result files "
      "under out_dir/results/<tracker>/<key>/ (each atomically) exactly as `tmtrack eval` does: the same code. "
      "ValueError when the key is not expected_key (when given). Returns the key.");
  m.def(
      "iou", [](const py::handle& a, const py::handle& b) { return iou(to_box(a, "iou"), to_box(b, "iou")); },
      py::arg("a"), py::arg("b"), "Intersection over union of two boxes.");
  m.def(
      "score",
      [](const py::handle& results, const py::handle& truth) {
        const auto r = to_boxes(results, "score");
        const auto t = to_boxes(truth, "score");
        if (r.size() != t.size()) {
          value_error("score: " + std::to_string(r.size()) + " result boxes but " + std::to_string(t.size()) +
                      " truth boxes; give one of each per frame");
        }
        const OnePassScores s = score_one_pass(r, t);
        py::dict d;
        d["frames_scored"] = s.frames_scored;
        d["auc"] = s.auc;
        d["precision20"] = s.precision20;
        d["normalised_precision_auc"] = s.normalised_precision_auc;
        d["mean_iou"] = s.mean_iou;
        d["success"] = std::vector<double>(s.success.begin(), s.success.end());
        d["precision"] = std::vector<double>(s.precision.begin(), s.precision.end());
        return d;
      },
      py::arg("results"), py::arg("truth"),
      "One-pass evaluation (OTB): success AUC, precision at 20 px, ... from per-frame boxes (None = no box).");

  m.def(
      "score_status",
      [](const py::handle& results, const std::vector<std::string>& statuses, const std::vector<double>& scores,
         const py::handle& truth) {
        const auto r = to_boxes(results, "score_status");
        const auto t = to_boxes(truth, "score_status");
        if (r.size() != t.size() || statuses.size() != t.size() || scores.size() != t.size()) {
          value_error("score_status: " + std::to_string(r.size()) + " result boxes, " +
                      std::to_string(statuses.size()) + " statuses, " + std::to_string(scores.size()) +
                      " scores and " + std::to_string(t.size()) + " truth boxes; give one of each per frame");
        }
        std::vector<ClaimFrame> frames;
        for (std::size_t i = 1; i < t.size(); ++i) {  // the first frame is the initial box: not a claim
          std::optional<Status> status;
          for (Status st : {Status::tracking, Status::coasting, Status::lost, Status::reacquired}) {
            if (statuses[i] == to_string(st)) status = st;
          }
          if (!status) {
            value_error("score_status: status '" + statuses[i] + "' of frame " + std::to_string(i + 1) +
                        " is not tracking, coasting, lost or reacquired");
          }
          const bool visible = t[i] && t[i]->valid();
          frames.push_back({*status == Status::tracking || *status == Status::reacquired, scores[i],
                            visible ? (r[i] ? iou(*r[i], *t[i]) : 0.0) : std::nan("")});
        }
        const ClaimScores c = score_claims(frames);
        const LongTermSequence lt(frames);
        const LongTermPoint best = long_term_scores({&lt}).best;
        const auto rate = [](double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); };
        py::dict d;
        d["claimed_frames"] = c.claimed;
        d["false_claims"] = c.false_claims;
        d["false_claim_rate"] = rate(c.false_claim_rate());
        d["unclaimed_frames"] = c.unclaimed;
        d["missed_frames"] = c.missed;
        d["missed_rate"] = rate(c.missed_rate());
        d["lt_precision"] = best.precision;
        d["lt_recall"] = best.recall;
        d["lt_f"] = best.f;
        d["lt_threshold"] = rate(best.threshold);
        return d;
      },
      py::arg("results"), py::arg("statuses"), py::arg("scores"), py::arg("truth"),
      "Whether a tracker's status can be trusted, as `tmtrack eval` measures it (include/tmtrack/eval/metrics.hpp): "
      "false-claim and missed rates and the long-term (VOT) precision, recall and F, from per-frame boxes (None = "
      "no box), statuses, scores (NaN = none) and truth boxes (None = absent). The first frame (the initial box) "
      "is left out.");

  py::class_<BearingCamera>(m, "Camera", "Pixels to bearing angles, Cai et al. 2015, Eq. (17)-(18).")
      .def_static(
          "from_sensor",
          [](const std::optional<py::dict>& params) {
            return BearingCamera::from_sensor(configured<SensorSpec>(params, "camera"));
          },
          py::arg("params") = py::none(), "A pinhole camera from its sensor (see params('camera')).")
      .def_static(
          "load", [](const std::string& path) { return BearingCamera::load(path); }, py::arg("path"),
          "Reads a camera file (a sensor description or an OpenCV calibration).")
      .def(
          "bearing",
          [](const BearingCamera& c, double u, double v) {
            const Bearing b = c.bearing({u, v});
            return std::make_pair(b.alpha, b.beta);
          },
          py::arg("u"), py::arg("v"), "(alpha, beta) in radians of pixel (u, v), 0-based continuous.")
      .def(
          "pixel",
          [](const BearingCamera& c, double alpha, double beta) {
            const Point p = c.pixel({alpha, beta});
            return std::make_pair(p.x, p.y);
          },
          py::arg("alpha"), py::arg("beta"), "The pixel (u, v) of a line of sight (inverse of bearing).")
      .def_property_readonly("fx", &BearingCamera::fx)
      .def_property_readonly("fy", &BearingCamera::fy)
      .def_property_readonly("principal_point",
                             [](const BearingCamera& c) {
                               const Point p = c.principal_point();
                               return std::make_pair(p.x, p.y);
                             })
      .def_property_readonly("size",
                             [](const BearingCamera& c) { return std::make_pair(c.size().width, c.size().height); });

  py::class_<PdController>(m, "PdController", "One axis of the PD controller with dead zone (Cai et al. 2015, Eq. 19).")
      .def(py::init([](const std::optional<py::dict>& params) {
             return std::make_unique<PdController>(configured<PdParams>(params, "pd"));
           }),
           py::arg("params") = py::none(), "See params('pd') for the fields.")
      .def("update", &PdController::update, py::arg("angle_rad"),
           "One control step: the force (N) for the angle measured in this sample; NaN angle (no measurement) -> 0.")
      .def("reset", &PdController::reset)
      .def_property_readonly("firings", &PdController::firings)
      .def_property_readonly("impulse_n_s", &PdController::impulse_n_s);

  py::class_<Scene>(m, "Scene", "A synthetic scene with exact ground truth; frames are rendered on demand.")
      .def_property_readonly("kind", [](const Scene& s) { return std::string(to_string(s.kind())); })
      .def_property_readonly("frames", [](const Scene& s) { return s.options().frames; })
      .def_property_readonly(
          "size", [](const Scene& s) { return std::make_pair(s.options().size.width, s.options().size.height); })
      .def(
          "render", [](const Scene& s, int frame) { return to_numpy(s.render(frame)); }, py::arg("frame"),
          "The image of frame (1-based): grey for the satellite scenes, BGR for ground.")
      .def(
          "truth",
          [](const Scene& s, int frame) {
            const FrameTruth t = s.truth(frame);
            py::dict d;
            d["frame"] = t.frame;
            d["box"] = to_tuple(t.box);
            d["angle_rad"] = t.angle_rad;
            d["scale"] = t.scale;
            d["visible_fraction"] = t.visible_fraction;
            d["illumination"] = t.illumination;
            d["blur_px"] = t.blur_px;
            d["distance_m"] = t.distance_m;
            return d;
          },
          py::arg("frame"), "The exact truth of frame (1-based): box (0-based), angle, scale, visibility, ...")
      .def("params", [](const Scene& s) { return field_list(s.params()); });
  m.def(
      "make_scene",
      [](const std::string& kind, int frames, std::uint64_t seed, std::pair<int, int> size,
         const std::string& condition, const std::optional<py::dict>& params) {
        SceneOptions o;
        o.frames = frames;
        o.seed = seed;
        o.size = {size.first, size.second};
        o.condition = parse_scene_condition(condition);
        return make_scene(parse_scene_kind(kind), o, to_param_map(params));
      },
      py::arg("kind"), py::arg("frames") = 300, py::arg("seed") = 1, py::arg("size") = std::make_pair(640, 480),
      py::arg("condition") = "none", py::arg("params") = py::none(),
      "A synthetic scene: 'satellite', 'occlusion' or 'ground' (see params(kind) for its fields).");
}
