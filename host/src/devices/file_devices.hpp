// Headless devices: recorded frames as a Camera, and a PatternDisplay that
// writes the pattern to an image file.
#pragma once

#include <string>
#include <vector>

#include "devices/camera.hpp"
#include "devices/display.hpp"

namespace fringe {

// Frames from image files (any format OpenCV reads), in order. Each capture
// returns the next file, stamped with the time it was captured (so a session
// treats it as exposed after the pattern was shown).
class FileCamera : public Camera {
public:
	// paths: image files, or one folder (its image files in name order).
	// loop: start again after the last one (else Error::NotFound at the end).
	explicit FileCamera(std::vector<std::string> paths, bool loop = false);
	// Loads every frame (all must have the size of the first; a requested
	// cfg.width/height must match it). Error::NotFound, Error::BadInput.
	Status start(const CameraConfig &cfg) override;
	Status capture(Frame &out, int timeout_ms) override;
	void stop() override;
	uint32_t width() const override { return w_; }
	uint32_t height() const override { return h_; }
	std::string name() const override;
	const std::vector<std::string> &files() const { return files_; }

private:
	std::vector<std::string> paths_, files_;
	std::vector<std::vector<uint8_t>> frames_; // packed rows, format fmt_
	bool loop_ = false, started_ = false;
	size_t next_ = 0;
	uint64_t seq_ = 0;
	uint32_t w_ = 0, h_ = 0;
	PixelFormat fmt_ = PixelFormat::BGR888;
};

// Writes each shown pattern to `path` (atomically; the format from the
// extension), with the time it was written as the shown time.
class ImageDisplay : public PatternDisplay {
public:
	ImageDisplay(std::string path, uint32_t width, uint32_t height);
	Status show(const RgbImage &img, int timeout_ms, int64_t &shown_ns) override;
	uint32_t width() const override { return w_; }
	uint32_t height() const override { return h_; }
	std::string name() const override { return "file " + path_; }
	unsigned shown() const { return shown_; }

private:
	std::string path_;
	uint32_t w_, h_;
	unsigned shown_ = 0;
};

// The folder's image files (png, jpg, jpeg, bmp, tif, tiff, ppm, pgm), sorted.
Status list_images(const std::string &dir, std::vector<std::string> &out);

// CLOCK_MONOTONIC now, in ns.
int64_t monotonic_ns();

} // namespace fringe
