// The Python module fringe._fringe (pybind11): the calibration, the decode
// into heights and points, the pattern and the grey-mode wrapped phase, as
// `fringe decode` does them. Result planes are numpy views of the C++
// buffers (no copy); each view keeps its result alive.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "calib/calibration.hpp"
#include "core/decoder.hpp"
#include "core/scan_result.hpp"
#include "io/colour.hpp"
#include "io/pattern_file.hpp"
#include "session/pipeline.hpp"

namespace py = pybind11;

namespace fringe::python {
namespace {

py::handle error_type; // fringe.Error (one reference kept for the process's life)

// A failed Status as fringe.Error(message) with .exit_code, the CLI's exit code.
[[noreturn]] void raise_status(const Status &s)
{
	py::object e = error_type(s.message());
	e.attr("exit_code") = s.exit_code();
	PyErr_SetObject(error_type.ptr(), e.ptr());
	throw py::error_already_set();
}

void check(const Status &s)
{
	if (!s)
		raise_status(s);
}

// A numpy view of m (dense rows of cols x channels elements of T), owned by base.
template <typename T> py::array view(const cv::Mat &m, int channels, py::handle base)
{
	std::vector<py::ssize_t> shape{m.rows, m.cols}, strides{py::ssize_t(m.step[0]), py::ssize_t(m.elemSize())};
	if (channels > 1) {
		shape.push_back(channels);
		strides.push_back(sizeof(T));
	}
	return py::array(py::dtype::of<T>(), shape, strides, m.data, base);
}

// An HxWxC uint8 frame as a dense view; Error::BadInput naming what is wrong.
py::array_t<uint8_t, py::array::c_style> frame_array(const py::array &a, int channels)
{
	if (a.dtype().kind() != 'u' || a.itemsize() != 1)
		raise_status({Error::BadInput, "frame: dtype " + std::string(py::str(a.dtype())) + ", expected uint8"});
	if (channels == 3 && (a.ndim() != 3 || a.shape(2) != 3))
		raise_status({Error::BadInput, "frame: shape must be (height, width, 3)"});
	if (channels == 1 && a.ndim() != 2)
		raise_status({Error::BadInput, "frame: shape must be (height, width)"});
	return py::array_t<uint8_t, py::array::c_style>::ensure(a);
}

std::string model_key(calib::ModelType t)
{
	switch (t) {
	case calib::ModelType::Geometric:
		return "geometric";
	case calib::ModelType::PerPixel:
		return "per-pixel";
	case calib::ModelType::None:
		break;
	}
	return "none";
}

struct Pattern {
	fringe_pattern pat{};
	std::vector<uint8_t> profile; // compensated coding-direction profile, empty = ideal

	py::array image() const
	{
		auto img = std::make_unique<RgbImage>();
		check(calib::render_pattern(pat, profile, *img));
		RgbImage *p = img.get();
		py::capsule owner(img.release(), [](void *q) { delete static_cast<RgbImage *>(q); });
		return py::array_t<uint8_t>({py::ssize_t(p->height), py::ssize_t(p->width), py::ssize_t(3)},
					    p->rgb.data(), owner);
	}
};

Pattern make_pattern(uint32_t width, uint32_t height, double period, int k, int n, bool vertical, int v_lo,
		     int v_hi, bool no_repeat)
{
	if (!(period >= 4 && period < 65536) || k < 1 || k > 255 || n < 1 || n > 255 || v_lo < 0 || v_hi > 255)
		raise_status({Error::Usage, "Pattern: period must be at least 4 px, k, n and v_lo, v_hi within 0..255"});
	fringe_pattern_config c{};
	c.width = width;
	c.height = height;
	c.orientation = vertical ? FRINGE_VERTICAL : FRINGE_HORIZONTAL;
	c.period_q16 = uint32_t(std::lround(period * 65536.0));
	c.k = uint8_t(k);
	c.n = uint8_t(n);
	c.v_lo = uint8_t(v_lo);
	c.v_hi = uint8_t(v_hi);
	c.no_repeat = no_repeat;
	Pattern p;
	int r = fringe_pattern_init(&p.pat, &c);
	if (r < 0)
		raise_status({Error::Usage, std::string("Pattern: ") + fringe_strerror(r)});
	return p;
}

// One decoded frame. Views share these planes.
struct Result {
	ScanResult r;
	cv::Mat mask;   // CV_8UC1, 1 where the pixel has a height (numpy bool)
	cv::Mat phase;  // CV_64FC1 absolute phase in fringes, NaN invalid
	cv::Mat colour; // CV_8UC3, RGB
};

struct Calibration {
	calib::Calibration cal;
	Decoder decoder;
	std::string path;

	std::unique_ptr<Result> decode(const py::array &frame, bool bgr) const
	{
		auto a = frame_array(frame, 3);
		auto res = std::make_unique<Result>();
		ScanResult &r = res->r;
		const int h = int(a.shape(0)), w = int(a.shape(1));
		Status s;
		{
			py::gil_scoped_release nogil;
			// The frame is borrowed for the call only (the band pipeline
			// reads it in place). The colour estimate treats the channels
			// alike, so an RGB frame gives an RGB colour plane.
			r.frame = cv::Mat(h, w, CV_8UC3, const_cast<uint8_t *>(a.data()));
			fringe_image img{a.data(), uint32_t(w), uint32_t(h), uint32_t(3 * w),
					 uint32_t(bgr ? FRINGE_FMT_BGR888 : FRINGE_FMT_RGB888)};
			PipelineOptions po;
			po.colour = true;
			s = process_frame(cal, decoder, img, r, po);
			if (s)
				s = check_and_apply(cal, r);
			if (s) {
				// The colour in RGB: the pipeline's estimate is in the frame's
				// order; the colour stage's surface plane is BGR (as the cloud's).
				cv::Mat c = r.colour;
				bool frame_order = true;
				if (c.empty() && !r.decode.surface.empty()) {
					c = r.decode.surface;
					frame_order = false;
				} else if (c.empty() && !estimate_colour(r.frame, r.decode, ColourOptions(), c))
					c = r.frame;
				if (!c.empty() && (bgr || !frame_order))
					cv::cvtColor(c, res->colour, cv::COLOR_BGR2RGB);
				else if (!c.empty())
					res->colour = c.data == r.frame.data ? c.clone() : c;
				// Where there is a height (mask.png's pixels): NaN != NaN.
				cv::compare(r.height_mm, r.height_mm, res->mask, cv::CMP_EQ);
				res->mask &= cv::Scalar(1);
				res->phase = phase_to_fringes(r.decode.phase);
			}
			r.frame.release();
		}
		check(s);
		return res;
	}
};

std::unique_ptr<Calibration> load_calibration(const std::string &path, unsigned threads)
{
	auto c = std::make_unique<Calibration>();
	c->path = path;
	check(calib::load(path, c->cal));
	check(calib::make_decoder(c->cal, c->decoder, threads));
	return c;
}

// Grey mode: wrapped phase of a plain sinusoidal fringe image.
struct GreyResult {
	DecodeResult d;
	cv::Mat mask, phase; // CV_8UC1 valid; CV_32FC1 radians in [0, 2 pi), NaN invalid
	double period = 0;
};

std::unique_ptr<GreyResult> wrapped_phase(const py::array &image, double period, bool vertical, unsigned threads)
{
	auto a = frame_array(image, 1);
	const uint32_t h = uint32_t(a.shape(0)), w = uint32_t(a.shape(1));
	auto g = std::make_unique<GreyResult>();
	fringe_image img{a.data(), w, h, w, FRINGE_FMT_GREY8};
	const uint32_t orient = vertical ? FRINGE_VERTICAL : FRINGE_HORIZONTAL;
	Status s;
	{
		py::gil_scoped_release nogil;
		uint32_t p_q16 = 0;
		if (period > 0) {
			p_q16 = uint32_t(std::lround(period * 65536.0));
		} else {
			std::vector<uint64_t> work(fringe_estimate_period_workspace_size(vertical ? w : h) / 8 + 1);
			if (fringe_estimate_period(&img, orient, work.data(), work.size() * 8, &p_q16) != 0)
				s = {Error::NoFringes, "wrapped_phase: no fringe period found in the image; pass period="};
		}
		Decoder dec;
		fringe_decode_config cfg{};
		cfg.mode = FRINGE_MODE_GREY;
		cfg.width = w;
		cfg.height = h;
		cfg.orientation = orient;
		cfg.period_q16 = p_q16;
		if (s)
			s = dec.init(cfg, threads);
		if (s)
			s = dec.decode(img, g->d);
		if (s) {
			g->period = p_q16 / 65536.0;
			g->mask = g->d.flags & cv::Scalar(FRINGE_PX_VALID);
			g->phase.create(int(h), int(w), CV_32FC1);
			const float two_pi = float(2 * M_PI), nanf = std::numeric_limits<float>::quiet_NaN();
			for (int y = 0; y < int(h); y++) {
				const uint32_t *p = g->d.phase.ptr<uint32_t>(y);
				const uint8_t *m = g->mask.ptr<uint8_t>(y);
				float *q = g->phase.ptr<float>(y);
				for (int x = 0; x < int(w); x++)
					q[x] = m[x] ? float(p[x] & 0xFFFFu) / 65536.0f * two_pi : nanf;
			}
		}
	}
	check(s);
	return g;
}

} // namespace
} // namespace fringe::python

PYBIND11_MODULE(_fringe, m)
{
	using namespace fringe;
	using namespace fringe::python;
	m.doc() = "libfringe: single-frame 3D scanning from De Bruijn colour-coded fringes";
	m.attr("__version__") = std::to_string(FRINGE_VERSION_MAJOR) + "." + std::to_string(FRINGE_VERSION_MINOR) + "." +
				std::to_string(FRINGE_VERSION_PATCH);
	error_type = PyErr_NewExceptionWithDoc("fringe.Error",
					       "A failure of libfringe; exit_code is the fringe command's exit code for it.",
					       PyExc_RuntimeError, nullptr);
	m.attr("Error") = error_type;

	py::class_<python::Pattern>(m, "Pattern", "A De Bruijn colour-coded fringe pattern (the projected image).")
		.def(py::init(&make_pattern), py::arg("width") = 1024, py::arg("height") = 768,
		     py::arg("period") = 16.0, py::arg("k") = 3, py::arg("n") = 4, py::arg("vertical") = true,
		     py::arg("v_lo") = 0, py::arg("v_hi") = 255, py::arg("no_repeat") = false)
		.def_static(
			"load",
			[](const std::string &path) {
				python::Pattern p;
				check(load_pattern(path, p.pat));
				return p;
			},
			py::arg("path"), "Reads a pattern.yaml (fringe pattern).")
		.def("save", [](const python::Pattern &p, const std::string &path) { check(save_pattern(path, p.pat)); },
		     py::arg("path"), "Writes a pattern.yaml.")
		.def("image", &python::Pattern::image, "The image to project: (height, width, 3) uint8 RGB.")
		.def_property_readonly("width", [](const python::Pattern &p) { return p.pat.width; })
		.def_property_readonly("height", [](const python::Pattern &p) { return p.pat.height; })
		.def_property_readonly("period", [](const python::Pattern &p) { return p.pat.period_q16 / 65536.0; },
				       "fringe period, projector px")
		.def_property_readonly("k", [](const python::Pattern &p) { return p.pat.k; })
		.def_property_readonly("n", [](const python::Pattern &p) { return p.pat.n; })
		.def_property_readonly("vertical", [](const python::Pattern &p) { return p.pat.orientation == FRINGE_VERTICAL; })
		.def_property_readonly("count", [](const python::Pattern &p) { return p.pat.count; }, "number of fringes")
		.def_property_readonly(
			"sequence",
			[](const python::Pattern &p) { return py::array_t<uint8_t>(py::ssize_t(p.pat.count), p.pat.seq); },
			"colour code of each fringe (a copy)")
		.def_property_readonly(
			"colours",
			[](const python::Pattern &p) {
				return py::array_t<uint8_t>({py::ssize_t(p.pat.k), py::ssize_t(3)}, &p.pat.colors[0][0]);
			},
			"RGB of each colour code (a copy)")
		.def("__repr__", [](const python::Pattern &p) {
			return "fringe.Pattern(" + std::to_string(p.pat.width) + "x" + std::to_string(p.pat.height) +
			       ", period " + std::to_string(p.pat.period_q16 / 65536.0).substr(0, 6) + " px, k " +
			       std::to_string(p.pat.k) + ", n " + std::to_string(p.pat.n) + ", " +
			       std::to_string(p.pat.count) + " fringes)";
		});

	py::class_<Result>(m, "Result", "One decoded frame. Every plane is a numpy view of the result's own buffer.")
		.def_property_readonly(
			"height", [](py::object s) { return view<float>(s.cast<Result &>().r.height_mm, 1, s); },
			"(H, W) float32 height above the reference plane, mm, NaN where invalid")
		.def_property_readonly(
			"points", [](py::object s) { return view<float>(s.cast<Result &>().r.points, 3, s); },
			"(H, W, 3) float32 x, y, z in mm (world frame), NaN where invalid")
		.def_property_readonly(
			"mask", [](py::object s) { return view<bool>(s.cast<Result &>().mask, 1, s); },
			"(H, W) bool, True where the pixel has a height (mask.png)")
		.def_property_readonly(
			"flags", [](py::object s) { return view<uint8_t>(s.cast<Result &>().r.decode.flags, 1, s); },
			"(H, W) uint8 validity flags (fringe.FLAG_*)")
		.def_property_readonly(
			"phase", [](py::object s) { return view<double>(s.cast<Result &>().phase, 1, s); },
			"(H, W) float64 absolute phase in fringes, NaN where invalid")
		.def_property_readonly(
			"phase_q16",
			[](py::object s) { return view<uint32_t>(s.cast<Result &>().r.decode.phase, 1, s); },
			"(H, W) uint32 absolute phase as libfringe gives it: fringes in 16.16, 0xFFFFFFFF invalid")
		.def_property_readonly(
			"quality", [](py::object s) { return view<uint8_t>(s.cast<Result &>().r.decode.quality, 1, s); },
			"(H, W) uint8 modulation U - L of the bounding extrema, DN")
		.def_property_readonly(
			"colour", [](py::object s) { return view<uint8_t>(s.cast<Result &>().colour, 3, s); },
			"(H, W, 3) uint8 RGB surface colour estimated from the frame")
		.def_property_readonly("valid", [](const Result &r) { return cv::countNonZero(r.mask); },
				       "pixels with a height")
		.def("__repr__", [](const Result &r) {
			return "fringe.Result(" + std::to_string(r.r.height_mm.cols) + "x" +
			       std::to_string(r.r.height_mm.rows) + ", " + std::to_string(cv::countNonZero(r.mask)) +
			       " valid pixels)";
		});

	py::class_<python::Calibration>(m, "Calibration", "A calibration file (fringe calibrate) and its decoder.")
		.def_static("load", &load_calibration, py::arg("path"), py::arg("threads") = 0,
			    "Reads and checks a calibration; threads = 0 decodes on every core.")
		.def("decode", &python::Calibration::decode, py::arg("frame"), py::arg("bgr") = false,
		     "Decodes an (H, W, 3) uint8 camera frame (RGB, or BGR with bgr=True) into a Result.")
		.def_property_readonly("width", [](const python::Calibration &c) { return c.cal.width; })
		.def_property_readonly("height", [](const python::Calibration &c) { return c.cal.height; })
		.def_property_readonly("model", [](const python::Calibration &c) { return model_key(c.cal.model); },
				       "'geometric' or 'per-pixel'")
		.def_property_readonly("period", [](const python::Calibration &c) { return c.cal.period_q16 / 65536.0; },
				       "fringe period seen by the camera, camera px")
		.def_property_readonly("has_camera", [](const python::Calibration &c) { return c.cal.ray_xy.size() > 0; },
				       "whether points (x, y) are available")
		.def_property_readonly(
			"pattern",
			[](const python::Calibration &c) {
				python::Pattern p;
				p.pat = c.cal.pattern;
				p.profile = c.cal.profile;
				return p;
			},
			"the pattern to project, with the calibration's compensated profile")
		.def("__repr__", [](const python::Calibration &c) {
			return "fringe.Calibration('" + c.path + "', " + std::to_string(c.cal.width) + "x" +
			       std::to_string(c.cal.height) + ", " + model_key(c.cal.model) + ")";
		});

	py::class_<GreyResult>(m, "GreyResult", "The wrapped phase of a grey fringe image.")
		.def_property_readonly(
			"phase", [](py::object s) { return view<float>(s.cast<GreyResult &>().phase, 1, s); },
			"(H, W) float32 wrapped phase, radians in [0, 2 pi), 0 at each trough, NaN where invalid")
		.def_property_readonly(
			"mask", [](py::object s) { return view<bool>(s.cast<GreyResult &>().mask, 1, s); })
		.def_property_readonly(
			"flags", [](py::object s) { return view<uint8_t>(s.cast<GreyResult &>().d.flags, 1, s); })
		.def_property_readonly(
			"quality", [](py::object s) { return view<uint8_t>(s.cast<GreyResult &>().d.quality, 1, s); })
		.def_property_readonly("period", [](const GreyResult &g) { return g.period; },
				       "fringe period used, px");

	m.def("wrapped_phase", &wrapped_phase, py::arg("image"), py::arg("period") = 0.0, py::arg("vertical") = true,
	      py::arg("threads") = 0,
	      "Wrapped phase of an (H, W) uint8 image of plain sinusoidal fringes (libfringe's grey mode); "
	      "period in px (0 = measure it).");

	m.attr("FLAG_VALID") = int(FRINGE_PX_VALID);
	m.attr("FLAG_DARK") = int(FRINGE_PX_DARK);
	m.attr("FLAG_SATURATED") = int(FRINGE_PX_SATURATED);
	m.attr("FLAG_NO_ORDER") = int(FRINGE_PX_NO_ORDER);
	m.attr("FLAG_EDGE") = int(FRINGE_PX_EDGE);
	m.attr("FLAG_RANGE") = int(FRINGE_PX_RANGE);
}
