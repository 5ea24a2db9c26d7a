// The output set of one decoded frame, shared by `fringe decode`, `fringe
// scan`, `fringe stream` and the demo. Fixed file names in the output folder:
//   height.png            16-bit height, scale and offset in tEXt (height_image.hpp)
//   height.tiff           32-bit float height, mm, NaN invalid
//   mask.png              255 valid, 0 invalid
//   cloud.ply             point cloud (ply.hpp): binary, or ASCII; valid points or organised
//   mesh.ply, mesh.stl    triangle mesh of the pixel grid with vertex normals (mesh.hpp)
//   preview.png           false-colour height with a colour bar in mm (preview.hpp)
//   profile_<name>.csv    cross sections (profile.hpp), one pair per --profile
//   profile_<name>.png
//   report.png            stage-by-stage report (report.hpp; needs a decode with stages)
//   phase.tiff            32-bit float decoded projector coding position (projector px, the
//                         column for vertical fringes), NaN where the height is not valid
//   quality.tiff          32-bit float 0..1, what each valid pixel's fringe order rests on
//                         (docs/FORMATS.md), NaN where the height is not valid; with quality
//
//   summary.json          the manifest, written last: frame name and CRC-32, every
//                         file's name, size and CRC-32 (atomic_file.hpp ResultDir)
//
// Command-line options (values as given to the CLI, parsed by parse_output_options):
//   --outputs LIST    comma-separated: ply, ply-ascii, organised, organised-nan, normals,
//                     quality, mesh, png16, tiff, mask, preview, report, phase, albedo, all,
//                     none (default: ply,png16,tiff,mask,preview). ply-ascii, organised,
//                     organised-nan, normals and quality imply ply; all = every file but
//                     ply-ascii/organised/normals/quality/mesh/phase (a full-size mesh.stl
//                     is ~100 MB: asked for by name).
//   --profile SPECS   row:Y, col:X or line:X0,Y0,X1,Y1 (px), several separated by ';' or
//                     spaces: --profile "row:480;line:0,0,1279,959"
//   --png-scale MM    height PNG step in mm (default: automatic, 1/2/5 x 10^k)
//   --png-offset MM   height PNG offset in mm (default: automatic)
//   --range LO:HI     preview colour range in mm (default: 0.5 .. 99.5 percentile)
//   --ascii           flag: cloud.ply in ASCII (as ply-ascii)
//   --organised       flag: cloud.ply organised (as organised)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/scan_result.hpp"
#include "core/status.hpp"
#include "io/colour.hpp"
#include "io/height_image.hpp"
#include "io/mesh.hpp"
#include "io/ply.hpp"
#include "io/preview.hpp"
#include "io/profile.hpp"
#include "io/report.hpp"

namespace fringe {

struct OutputOptions {
	bool ply = true, height_png = true, height_tiff = true, mask = true, preview = true;
	bool report = false;
	bool phase = false;       // phase.tiff
	bool albedo = false;      // albedo.png: the decoder's surface colour estimate
	bool mesh = false;        // mesh.ply and mesh.stl (mesh.hpp)
	bool ply_normals = false; // per-vertex normals in cloud.ply
	PlyOptions ply_opt;       // ascii, organised, quality
	MeshOptions mesh_opt;
	HeightPngOptions png;
	PreviewOptions preview_opt;
	ReportOptions report_opt;
	ColourOptions colour;     // when the result carries no colour plane
	std::vector<ProfileSpec> profiles;
};

// The decoded projector coding position (CV_32FC1, projector px; NaN where
// r.height_mm is not finite, or everywhere valid when r has no height map).
// Error::BadInput without a phase plane or a projector period.
Status projector_position(const ScanResult &r, cv::Mat &out);
// The quality plane (CV_32FC1): the decoder's confidence / 255 where the
// height is valid, NaN elsewhere. Error::BadInput without a confidence plane.
Status quality_image(const ScanResult &r, cv::Mat &out);

// What was written, for --json summaries.
struct OutputSummary {
	size_t vertices = 0;             // points in cloud.ply
	size_t faces = 0;                // triangles in mesh.ply / mesh.stl
	bool ply_colour = false;         // cloud.ply has red/green/blue
	HeightPngInfo png;               // scale, offset and clipped count of height.png
	double preview_lo = 0, preview_hi = 0;
};

// The option names parse_output_options understands (without "--"), for
// cli::Args::only(), and their help text.
const std::vector<std::string> &output_option_keys();
const char *output_options_help();

// Parses the output options out of key -> value (keys without "--"; others
// are ignored) into out, starting from out's current values. Error::Usage
// on a bad value, naming the option.
Status parse_output_options(const std::map<std::string, std::string> &opts, OutputOptions &out);

// Writes the set opt asks for as one result folder dir (io/atomic_file.hpp
// ResultDir: built in a private folder beside dir, summary.json last, then
// published by one rename; parents created if missing); appends each path
// published to *written. On any failure nothing is published: dir keeps its
// previous set, or does not exist. Error::Output (a file or the folder
// cannot be written, dir is not a result folder), Error::BadInput (a plane
// missing or of the wrong type for an output asked for), Error::Usage
// (heights outside height.png's range under --png-strict),
// Error::Interrupted (SIGINT/SIGTERM).
Status write_outputs(const ScanResult &r, const OutputOptions &opt, const std::string &dir,
		     std::vector<std::string> *written, OutputSummary *summary = nullptr);

// CRC-32 of a frame's pixels, row by row (the manifest's frame_crc32).
uint32_t frame_crc32(const cv::Mat &frame);

} // namespace fringe
