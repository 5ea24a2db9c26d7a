// DrmDisplay: the pattern full screen on a DRM/KMS connector (dumb buffers,
// modeset, page flips with completion timestamps), restoring the previous
// CRTC on close. The connector/mode choice and the blit are plain functions
// so they can be tested without a device.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/display.hpp"

namespace fringe {

struct DrmMode {
	uint32_t width = 0, height = 0, refresh_hz = 0;
	bool preferred = false;
};

struct DrmConnectorDesc {
	uint32_t id = 0;
	std::string name;        // "HDMI-A-1"
	bool connected = false;
	bool hdmi = false;
	std::vector<DrmMode> modes;
};

// Picks a connector: `want` by name (it must be connected), else the first
// connected HDMI connector, else the first connected one. Error::NotFound
// naming what exists when nothing fits.
Status select_connector(const std::vector<DrmConnectorDesc> &c, const std::string &want, size_t &idx);

// Picks a mode: width x height (@ hz if hz > 0) exactly; else that size at
// any refresh (the highest); else the preferred mode; else the first. A zero
// width asks for the preferred mode. `note` says when it fell back.
Status select_mode(const std::vector<DrmMode> &m, uint32_t width, uint32_t height, uint32_t hz, size_t &idx,
		   std::string &note);

// Copies img (RGB888) centred into an XRGB8888 buffer of w x h with pitch
// bytes per row; the rest is black. Error::BadInput if img does not fit.
Status blit_xrgb8888(const RgbImage &img, uint8_t *dst, uint32_t w, uint32_t h, uint32_t pitch);

struct DrmConfig {
	std::string card;        // "/dev/dri/card1", "card1" or empty: the first card with a connected display
	std::string connector;   // "HDMI-A-1" or empty: the first connected HDMI
	uint32_t width = 0, height = 0, refresh_hz = 0; // 0 = the preferred mode
};

class DrmDisplay : public PatternDisplay {
public:
	DrmDisplay();
	~DrmDisplay() override;
	// Error::NotFound (no device, no connected display), Error::Permission
	// (cannot open the node, or not DRM master), Error::Device.
	Status open(const DrmConfig &cfg);
	// Restores the CRTC found at open() and frees the buffers.
	void close();
	Status show(const RgbImage &img, int timeout_ms, int64_t &shown_ns) override;
	uint32_t width() const override;
	uint32_t height() const override;
	std::string name() const override;
	// vblank sequence of the last flip and the frames skipped before it.
	uint32_t last_sequence() const;
	uint32_t skipped() const;
	std::string mode_note() const;

	// Every connector on every card (connected or not), with its modes.
	static Status list(std::vector<DisplayInfo> &out);

private:
	struct Impl;
	std::unique_ptr<Impl> impl_;
};

} // namespace fringe
