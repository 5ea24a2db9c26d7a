// Calibration: everything the runtime needs to turn a decoded frame into
// heights and points, in one versioned, checked file (docs/method.md §5).
//
// File: OpenCV FileStorage YAML, large arrays as !!binary (base64). Keys, in
// order: format, version, created, camera size, the pattern (all of struct
// fringe_pattern incl. its sequence), the compensated profile, hue centres,
// camera-side period, decode options, the phase-correction table, the
// colour mixing (optional: files without it load with it unmeasured), the
// reference phase (its projective model or the per-pixel map), the model
// (type, parameters, per-pixel a and b), the camera model, the projector
// model (optional, like the colour mixing), the fit report,
// then `checksum` (FNV-1a 64 over the content, see content_hash()) and the end
// marker. Loading checks, in order: the file is complete (end marker),
// format, version, camera size, array sizes, finiteness, ranges, checksum;
// each failure has its own message and Error::Calibration.
//
// The compact file (docs/FORMATS.md, "Calibration file"; any name but *.yaml, *.yml,
// by convention *.fcal): a magic, the same text without the four per-pixel
// maps (one writer for both), then the maps the library's height stage
// consumes (struct fringe_height_px: ref_phase_q16, s_q30, m_um) losslessly
// compressed (io/plane_codec.hpp), so it gives the YAML file's heights bit
// for bit at about a quarter of its size. Its checksum covers the text's fields
// and the blocks' own checksums. The loader tells the forms by the magic.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "calib/colour_calib.hpp"
#include "calib/fit.hpp"
#include "calib/projector_calib.hpp"
#include "core/camera_model.hpp"
#include "core/decoder.hpp"
#include "core/scan_result.hpp"
#include "core/status.hpp"
#include "devices/display.hpp"
#include "fringe/fringe.h"

namespace fringe::calib {

// Version of the file layout; bump on any change of keys or meaning.
constexpr int kFileVersion = 2; // 2: the measurement volume

enum class ModelType : int { None = 0, Geometric = 1, PerPixel = 2 };
const char *model_name(ModelType t);

// The reference plane's absolute phase: a projective model of the pixel
// (compact) when it fits the measurement, else the measured map.
struct ReferencePhase {
	bool compact = false;
	ProjectivePhase model;   // always fitted; used when compact
	double model_rms_percent = 0; // measured - model, RMS, % of one fringe
	cv::Mat measured_q16;    // CV_32SC1 holding uint32 phase q16 (FRINGE_PHASE_INVALID); stored when !compact
	cv::Mat coverage;        // CV_8UC1, 1 where the plane was decoded (or reachable by the model)
};

struct Calibration {
	// Acquisition and decode.
	fringe_pattern pattern{};       // the whole pattern, incl. sequence
	std::vector<uint8_t> profile;   // compensated coding-direction RGB profile (3 * coding length), empty = ideal
	uint8_t k = 0;                  // hue centres in use (the pattern's k)
	uint16_t hue_centre_turn16[FRINGE_MAX_K] = {};
	uint32_t period_q16 = 0;        // fringe period seen by the camera, camera px, 16.16
	uint32_t demod = FRINGE_DEMOD_DEFAULT;
	std::vector<int16_t> phase_corr; // empty, or FRINGE_PHASE_CORR_SIZE entries (turn16)
	ColourMixing colour_mix;        // camera channel mixing on the reference plane (optional key colour_mixing)
	bool colour_stage = true;       // the decoder's colour stage (with the mixing; key colour_stage)
	// Geometry.
	uint32_t width = 0, height = 0; // camera frame size
	ReferencePhase reference;
	ModelType model = ModelType::None;
	GeometricModel geometric;       // parameters when model == Geometric
	cv::Mat a, b;                   // CV_32FC1 per-pixel 1/h = a + b/d (1/mm, fringes/mm); 0 where unknown
	CameraModel camera;             // camera-to-plane mapping, for x and y (invalid: no points)
	ProjectorModel projector;       // fitted from board views (optional key projector; unfitted if absent)
	std::string created;            // UTC, ISO 8601
	std::string note;               // free text: how it was made
	// Fit report (kept in the file for reference).
	std::vector<double> target_heights_mm, target_rms_mm;
	double phase_error_percent = 0; // reference-plane MAPE with the stored profile and correction
	// The measurement volume, mm above the reference plane: heights outside
	// are not valid (FRINGE_PX_RANGE). From the targets with a margin
	// (default_volume), or given (fringe calibrate --volume).
	double volume_mm[2] = {0, 0};

	// Derived at build()/load(), not stored: the libfringe per-pixel height map.
	std::vector<fringe_height_px> height_px;
	long height_valid = 0;
	std::vector<float> ray_xy; // per pixel (d_x / d_z, d_y / d_z) of the camera ray; empty without a camera model

	// Reference phase of the pixel in fringes (NaN where unknown).
	cv::Mat reference_fringes() const;
	// Builds height_px from the reference and a, b, then the rays.
	// Error::Calibration when no pixel can be used.
	Status build();
	// ray_xy from the camera model: exact per pixel (exact) or by cells
	// interpolated within kRayToleranceMm (calibration.cpp, build_rays).
	void build_rays(bool exact = false);
	// Lateral error allowed to interpolated rays, over the volume: 0.5 um.
	static constexpr double kRayToleranceMm = 0.0005;
	// The libfringe height map view over height_px.
	fringe_height_map height_map() const;
	uint32_t coding_length() const
	{
		return pattern.orientation == FRINGE_HORIZONTAL ? pattern.height : pattern.width;
	}
};

// The default measurement volume for targets at these heights (mm): from
// the lowest (or the reference plane, 0) to the highest, widened on each side
// by 1.5 times the targets' span, at least 10 mm (0..40 mm targets: -60 .. 100 mm;
// the thesis scenes reach 80 mm).
void default_volume(const std::vector<double> &target_heights_mm, double volume_mm[2]);

// The decoder configuration a calibration implies (borrows cal.pattern and
// cal.phase_corr: cal must outlive the decoder). The colour stage is on when
// the mixing was measured and colour_stage is set.
fringe_decode_config decode_config(const Calibration &cal);
Status make_decoder(const Calibration &cal, Decoder &dec, unsigned threads = 0);

// The projector image for a pattern and an optional profile (empty = ideal).
Status render_pattern(const fringe_pattern &pat, const std::vector<uint8_t> &profile, RgbImage &out);

// Whether result, decoded with cal, has a pixel decoded. Error::NoFringes
// if not. (Whether it fits the head is judged by apply(), from the heights.)
Status check_frame(const Calibration &cal, const ScanResult &result);

// Fills result.height_mm (CV_32FC1, NaN where invalid) and result.points
// (CV_32FC3 world mm, NaN where invalid or without a camera model) from
// result.decode; updates result.decode.flags (FRINGE_PX_RANGE: off the model
// or outside the measurement volume). Only pixels still flagged
// FRINGE_PX_VALID get a height or a point. Error::NoFringes (nothing filled)
// when the frame does not fit the calibrated head: too many pixels outside
// the volume (fringe_height_check; with fringes spaced unlike the
// calibration's, named another pattern).
Status apply(const Calibration &cal, ScanResult &result);
// apply() in bands (the band pipeline, session/pipeline.hpp): apply_begin
// checks the sizes and allocates the planes, apply_rows fills rows
// [y0, y1) and counts into n (bands on threads, each with its own n),
// apply_end judges the summed counts (and releases the planes on a
// mismatch). The same planes and flags as apply() for any split.
struct ApplyCounts {
	long valid = 0;         // heights written
	long out_of_volume = 0; // pixels flagged FRINGE_PX_RANGE
};
Status apply_begin(const Calibration &cal, ScanResult &result);
Status apply_rows(const Calibration &cal, ScanResult &result, uint32_t y0, uint32_t y1, ApplyCounts &n);
Status apply_end(const Calibration &cal, ScanResult &result, const ApplyCounts &n);

// The file. The checksum: of the YAML file without map_digests, of the
// compact file with its map blocks' checksums in place of the four maps.
uint64_t content_hash(const Calibration &cal, const std::vector<uint64_t> *map_digests = nullptr);
// The file's bytes, unchecked (for tests and fuzzers that make damaged files).
Status to_text(const Calibration &cal, std::string &text);
// The compact file's bytes (needs height_px, from build() or a load).
Status to_compact(const Calibration &cal, std::string &bytes);
// Whether save() writes path as YAML (*.yaml, *.yml) rather than compact.
bool is_yaml_name(const std::string &path);
// to_text or to_compact by the name, then load_from_string (a calibration
// its own loader would refuse, for example with a NaN out of a fit, is
// Error::Calibration and not written), then write_atomic_bytes. A
// calibration loaded from a compact file has no a and b: not written as YAML.
Status save(const Calibration &cal, const std::string &path);
// expect_width/height: the camera's frame size (0 = do not check).
Status load(const std::string &path, Calibration &cal, uint32_t expect_width = 0, uint32_t expect_height = 0);
// The same from the file's bytes, either form (for tests and fuzzers).
Status load_from_string(const std::string &bytes, Calibration &cal, uint32_t expect_width = 0,
			uint32_t expect_height = 0);

std::string utc_now_iso8601();

} // namespace fringe::calib
