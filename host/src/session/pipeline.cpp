#include "session/pipeline.hpp"

#include <atomic>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace fringe {

void frame_rows_to_bgr(const fringe_image &frame, uint32_t y0, uint32_t y1, cv::Mat &bgr)
{
	cv::Mat src(int(y1 - y0), int(frame.width), CV_8UC3, const_cast<uint8_t *>(frame.data) + size_t(y0) * frame.stride,
		    frame.stride);
	cv::Mat dst = bgr.rowRange(int(y0), int(y1));
	if (frame.format == FRINGE_FMT_BGR888)
		src.copyTo(dst);
	else
		cv::cvtColor(src, dst, cv::COLOR_RGB2BGR);
}

fringe_image bgr_view(const cv::Mat &bgr)
{
	return fringe_image{bgr.data, uint32_t(bgr.cols), uint32_t(bgr.rows), uint32_t(bgr.step[0]), FRINGE_FMT_BGR888};
}

Status process_frame(const calib::Calibration &cal, const Decoder &dec, const fringe_image &frame, ScanResult &r,
		     const PipelineOptions &opt)
{
	r.applied = false;
	if (!frame.data || (frame.format != FRINGE_FMT_RGB888 && frame.format != FRINGE_FMT_BGR888) ||
	    frame.stride < 3ull * frame.width)
		return {Error::BadInput, "decode: frame must be 8-bit RGB888 or BGR888 with a stride of at least 3 x width"};
	const bool copy = frame.data != r.frame.data;
	if (copy)
		r.frame.create(int(frame.height), int(frame.width), CV_8UC3);
	Status s = calib::apply_begin(cal, r);
	if (!s)
		return s;
	// The surface colour is the decoder's (colour mode); the host's estimate
	// only without it: along rows in the bands, along columns (horizontal
	// fringes) it needs whole columns, so after the bands.
	const double period = opt.colour_opt.period_px > 0 ? opt.colour_opt.period_px : cal.period_q16 / 65536.0;
	const bool colour = opt.colour && !dec.gives_surface() && period >= 2 && period < 4096;
	const bool colour_rows = dec.state().cfg.orientation != FRINGE_HORIZONTAL;
	if (colour)
		r.colour.create(int(frame.height), int(frame.width), CV_8UC3);
	std::vector<calib::ApplyCounts> counts(dec.threads());
	std::atomic<uint32_t> rows{0};
	s = dec.decode(frame, r.decode, opt.stages, [&](unsigned t, uint32_t y0, uint32_t y1) {
		if (copy)
			frame_rows_to_bgr(frame, y0, y1, r.frame);
		rows += y1 - y0;
		Status bs = calib::apply_rows(cal, r, y0, y1, counts[t]);
		if (bs && colour && colour_rows)
			estimate_colour_rows(r.frame, period, opt.colour_opt, int(y0), int(y1), r.colour);
		return bs;
	});
	if (copy && rows != frame.height) // stopped before the bands: no copy of the frame
		r.frame.release();
	if (!s) {
		r.height_mm.release();
		r.points.release();
		r.colour.release();
		return s;
	}
	r.applied = true;
	r.applied_valid = r.applied_out_of_volume = 0;
	for (const calib::ApplyCounts &c : counts) {
		r.applied_valid += c.valid;
		r.applied_out_of_volume += c.out_of_volume;
	}
	if (colour && !colour_rows) {
		ColourOptions o = opt.colour_opt;
		o.axis = CodingAxis::Columns;
		o.period_px = period;
		if (!estimate_colour(r.frame, r.decode, o, r.colour))
			r.colour.release();
	}
	return Status::ok();
}

Status check_and_apply(const calib::Calibration &cal, ScanResult &r)
{
	Status s = calib::check_frame(cal, r);
	if (!s || !r.applied)
		return s ? calib::apply(cal, r) : s;
	calib::ApplyCounts n;
	n.valid = r.applied_valid;
	n.out_of_volume = r.applied_out_of_volume;
	return calib::apply_end(cal, r, n);
}

} // namespace fringe
