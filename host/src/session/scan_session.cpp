#include "session/scan_session.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace fringe {

namespace {

using Clock = std::chrono::steady_clock;

int ms_left(Clock::time_point deadline)
{
	auto l = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
	return l > 0 ? int(l) : 0;
}

} // namespace

static Status check_frame_view(const Frame &f)
{
	if (!f.data || f.width == 0 || f.height == 0 || f.stride < f.width * 3)
		return {Error::BadInput, "camera: empty or malformed frame"};
	return Status::ok();
}

Status frame_to_bgr(const Frame &f, cv::Mat &bgr)
{
	if (Status s = check_frame_view(f); !s)
		return s;
	cv::Mat view(int(f.height), int(f.width), CV_8UC3, const_cast<uint8_t *>(f.data), f.stride);
	if (f.format == PixelFormat::BGR888)
		view.copyTo(bgr);
	else
		cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
	return Status::ok();
}

ScanSession::ScanSession(Head &head, const ScanOptions &opt) : h_(head), opt_(opt) {}

ScanSession::~ScanSession()
{
	close();
}

int64_t ScanSession::period_ns() const
{
	uint32_t us = h_.projector_setup.frame_period_us ? h_.projector_setup.frame_period_us : 16667;
	return int64_t(us) * 1000;
}

Status ScanSession::open()
{
	close();
	if (!h_.camera || !h_.display)
		return {Error::Usage, "session: the head has no camera or no display"};
	if (opt_.pattern.width == 0 || opt_.pattern.height == 0)
		return {Error::Usage, "session: no pattern image"};
	Status s;
	if (h_.projector) {
		// A USB error may be the DLPC350 re-enumerating: reopen and try once more.
		for (int attempt = 0; attempt < 2; attempt++) {
			s = h_.projector->open();
			if (s && opt_.configure_projector)
				s = h_.projector->configure(h_.projector_setup);
			if (s || (s.code() != Error::Device && s.code() != Error::Timeout))
				break;
			st_.last_event = s.message();
		}
		if (!s)
			return s;
	}
	if (h_.trigger) {
		s = h_.trigger->open(h_.trigger_config);
		if (!s)
			return s;
	}
	s = h_.camera->start(h_.camera_config);
	if (!s)
		return s;
	open_ = true;
	shown_ = false;
	return Status::ok();
}

void ScanSession::close()
{
	if (open_ && h_.camera)
		h_.camera->stop();
	open_ = false;
	shown_ = false;
}

Status ScanSession::wait_on(int64_t shown_ns)
{
	const int lat = opt_.latency_frames >= 0 ? opt_.latency_frames : (h_.projector ? 1 : 0);
	const int64_t expect = shown_ns + lat * period_ns();
	st_.shown_ns = shown_ns;
	st_.by_trigger = false;
	if (!h_.trigger || h_.trigger_config.input_line < 0) {
		st_.on_ns = expect;
		return Status::ok();
	}
	// Edges before this belong to the image that was on before.
	const int64_t earliest = lat > 0 ? expect - period_ns() / 2 : shown_ns;
	auto deadline = Clock::now() + std::chrono::milliseconds(opt_.trigger_timeout_ms);
	for (;;) {
		int64_t ts = 0;
		Status s = h_.trigger->wait_edge(ms_left(deadline), ts);
		if (s.code() == Error::Timeout)
			return {Error::Timeout, "session: no trigger edge within " + std::to_string(opt_.trigger_timeout_ms) +
							" ms of showing the pattern (" + std::to_string(st_.early_edges) +
							" earlier edges ignored): " + s.message()};
		if (!s)
			return s;
		if (ts >= earliest) {
			st_.on_ns = ts;
			st_.by_trigger = true;
			return Status::ok();
		}
		st_.early_edges++;
	}
}

Status ScanSession::show()
{
	if (!open_)
		return {Error::Internal, "session: show() before open()"};
	Status s;
	if (h_.trigger && h_.trigger_config.input_line >= 0 && !(s = h_.trigger->flush()))
		return s;
	int64_t shown = 0;
	s = h_.display->show(opt_.pattern, opt_.show_timeout_ms, shown);
	if (!s)
		return s;
	st_.early_edges = 0;
	s = wait_on(shown);
	if (!s)
		return s;
	after_ns_ = st_.on_ns;
	settle_left_ = opt_.settle_frames >= 0 ? opt_.settle_frames : h_.settle_frames;
	shown_ = true;
	return Status::ok();
}

Status ScanSession::capture(const DecodeFn &decode, ScanResult &out)
{
	if (!shown_)
		return {Error::Internal, "session: capture() before show()"};
	st_.stale = st_.dropped = st_.settled = 0;
	auto deadline = Clock::now() + std::chrono::milliseconds(opt_.capture_timeout_ms);
	Frame f;
	for (;;) {
		f = Frame{};
		int left = ms_left(deadline);
		Status s = left > 0 ? h_.camera->capture(f, left)
				    : Status(Error::Timeout, "camera: no frame in time");
		if (s.code() == Error::Timeout)
			return {Error::Timeout, "session: no frame exposed after the pattern within " +
							std::to_string(opt_.capture_timeout_ms) + " ms (" +
							std::to_string(st_.stale) + " stale, " + std::to_string(st_.dropped) +
							" dropped, " + std::to_string(st_.settled) + " settling)"};
		if (s.code() == Error::BadInput) { // a dropped frame: the next may be fine
			st_.last_event = s.message();
			if (++st_.dropped > opt_.max_dropped)
				return {Error::Device, "session: " + std::to_string(st_.dropped) +
							       " frames dropped in a row (last: " + s.message() + ")"};
			continue;
		}
		if (!s)
			return s;
		if (f.timestamp_ns < after_ns_) { // exposed before the pattern was on (or already used)
			if (++st_.stale > opt_.max_stale)
				return {Error::Device, "session: " + std::to_string(st_.stale) +
							       " frames in a row stamped before the pattern was on (camera "
							       "and trigger on different clocks?)"};
			continue;
		}
		if (settle_left_ > 0) {
			settle_left_--;
			st_.settled++;
			after_ns_ = f.timestamp_ns + 1;
			continue;
		}
		break;
	}
	out = ScanResult{};
	out.sequence = f.sequence;
	out.timestamp_ns = f.timestamp_ns;
	out.source = h_.camera->name();
	st_.frame_ns = f.timestamp_ns;
	after_ns_ = f.timestamp_ns + 1; // the next scan needs a newer frame
	if (Status s = check_frame_view(f); !s)
		return s;
	st_.scans++;
	// Decoded from the held buffer, which goes back to the camera after.
	const fringe_image view{f.data, f.width, f.height, f.stride,
				f.format == PixelFormat::BGR888 ? uint32_t(FRINGE_FMT_BGR888) : uint32_t(FRINGE_FMT_RGB888)};
	Status s = decode ? decode(view, out) : Status::ok();
	if (out.frame.empty()) {
		Status c = frame_to_bgr(f, out.frame);
		if (s)
			s = c;
	}
	return s;
}

Status ScanSession::scan(const DecodeFn &decode, ScanResult &out)
{
	if (!shown_ || opt_.reshow_each_scan) {
		Status s = show();
		if (!s)
			return s;
	}
	return capture(decode, out);
}

Status run_scan(Head &head, const ScanOptions &opt, const DecodeFn &decode, ScanResult &out, ScanStats *stats)
{
	ScanSession ss(head, opt);
	Status s = ss.open();
	if (s)
		s = ss.scan(decode, out);
	if (stats)
		*stats = ss.stats();
	ss.close();
	return s;
}

Status run_stream(Head &head, const ScanOptions &opt, const DecodeFn &decode,
		  const std::function<Status(const ScanResult &, const ScanStats &)> &on_result)
{
	ScanSession ss(head, opt);
	Status s = ss.open();
	for (unsigned n = 0; s && (opt.count == 0 || n < opt.count); n++) {
		if (opt.stop && opt.stop())
			break;
		ScanResult r;
		s = ss.scan(decode, r);
		if (s && on_result)
			s = on_result(r, ss.stats());
	}
	ss.close();
	return s;
}

} // namespace fringe
