#include "common/synth_calib.hpp"

namespace fringe {

Status synth_calibration(const fringe_decode_config &cfg, const fringe_image &img, calib::Calibration &c)
{
	Decoder dec;
	DecodeResult ref;
	Status s = dec.init(cfg, 1);
	if (!s || !(s = dec.decode(img, ref)))
		return s;
	c.pattern = *cfg.pattern;
	c.width = cfg.width;
	c.height = cfg.height;
	c.period_q16 = cfg.period_q16;
	c.height_px.resize(size_t(c.width) * c.height);
	c.ray_xy.resize(c.height_px.size() * 2);
	const uint32_t *ph = reinterpret_cast<const uint32_t *>(ref.phase.data);
	for (size_t i = 0; i < c.height_px.size(); i++) {
		const uint32_t rp = ph[i] == FRINGE_PHASE_INVALID ? FRINGE_PHASE_INVALID : ph[i] - 3277; // 0.05 fringe
		if (fringe_height_px_from_model(1.0 / 500.0, 0.01, rp, &c.height_px[i]) < 0)
			return {Error::Internal, "synthetic calibration: height model out of range"};
		c.ray_xy[2 * i] = float((double(i % c.width) - c.width / 2.0) / c.width);
		c.ray_xy[2 * i + 1] = float((double(i / c.width) - c.height / 2.0) / c.width);
	}
	c.camera.C = Eigen::Vector3d(0, 0, 500);
	return Status::ok();
}

} // namespace fringe
