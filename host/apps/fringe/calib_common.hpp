// Pieces shared by `fringe calibrate`, `calibrate-camera` and `compensate`:
// the pattern they use, number formatting, PNG output, the simulated head as
// a calib::Capture, and the wait for the user's Enter between captures.
#pragma once

#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "calib/camera_calib.hpp"
#include "calib/procedure.hpp"
#include "cli.hpp"
#include "io/atomic_file.hpp"
#include "io/pattern_file.hpp"
#include "platform/sim/render.hpp"

namespace fringe::cli {

inline std::string fmt(double v, int decimals, int width = 0)
{
	char b[64];
	std::snprintf(b, sizeof b, "%*.*f", width, decimals, v);
	return b;
}

inline Status write_png(const std::string &path, const cv::Mat &bgr)
{
	std::vector<uint8_t> buf;
	if (!cv::imencode(".png", bgr, buf))
		return {Error::Output, "cannot encode " + path};
	return write_atomic_bytes(path, std::string(buf.begin(), buf.end()));
}

// --pattern FILE, else the default pattern (fringe_pattern_init defaults) at
// the projector's size.
inline Status load_or_default_pattern(const Args &a, uint32_t w, uint32_t h, fringe_pattern &pat)
{
	if (a.has("pattern"))
		return load_pattern(a.str("pattern"), pat);
	fringe_pattern_config cfg{};
	cfg.width = w;
	cfg.height = h;
	int r = fringe_pattern_init(&pat, &cfg);
	if (r < 0)
		return {Error::Usage, std::string("pattern: ") + fringe_strerror(r)};
	return Status::ok();
}

// The simulated camera at a fraction of its resolution (faster runs).
inline void sim_scale_camera(sim::Scene &sc, double f)
{
	if (f >= 1.0)
		return;
	CameraModel &c = sc.camera;
	c.width = static_cast<uint32_t>(std::lround(c.width * f));
	c.height = static_cast<uint32_t>(std::lround(c.height * f));
	c.fx *= f;
	c.fy *= f;
	c.cx = (c.cx + 0.5) * f - 0.5;
	c.cy = (c.cy + 0.5) * f - 0.5;
	sc.radiometry.blur_sigma_px *= f;
}

// --board-size CxR (inner corners) and --square MM of a printed chessboard.
inline Status parse_board_spec(const Args &a, calib::BoardSpec &b)
{
	Status s = a.num("square", 8, 0.1, 1000, b.square_mm);
	if (!s || !a.has("board-size"))
		return s;
	int c = 0, r = 0;
	char tail;
	if (std::sscanf(a.str("board-size").c_str(), "%dx%d%c", &c, &r, &tail) != 2 || c < 3 || r < 3 || c > 100 ||
	    r > 100 || c == r)
		return {Error::Usage, "--board-size is CxR inner corners, 3..100 each and C != R (e.g. 9x6)"};
	b.cols = c;
	b.rows = r;
	return Status::ok();
}

// Each capture is a new render with the next noise seed.
inline calib::Capture sim_capture(std::shared_ptr<const sim::Scene> scene, uint64_t seed)
{
	auto counter = std::make_shared<uint64_t>(seed);
	return [scene, counter](const RgbImage &pattern, cv::Mat &frame) -> Status {
		return sim::render(*scene, pattern, (*counter)++, frame, nullptr);
	};
}

// Prints prompt; with seconds > 0 waits for Enter on stdin, at most seconds
// (Error::Timeout), Error::Usage when stdin is closed.
inline Status wait_enter(const Args &a, double seconds, const std::string &prompt)
{
	info(a, prompt);
	if (seconds <= 0)
		return Status::ok();
	info(a, "  press Enter when it is in place");
	pollfd p{STDIN_FILENO, POLLIN, 0};
	int r = poll(&p, 1, static_cast<int>(seconds * 1000));
	if (r <= 0)
		return {Error::Timeout, "no answer within " + fmt(seconds, 0) + " s"};
	char buf[256];
	if (read(STDIN_FILENO, buf, sizeof buf) <= 0)
		return {Error::Usage, "stdin closed"};
	return Status::ok();
}

} // namespace fringe::cli
