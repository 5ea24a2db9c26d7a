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
//
// Command-line options (values as given to the CLI, parsed by parse_output_options):
//   --outputs LIST    comma-separated: ply, ply-ascii, organised, organised-nan, normals,
//                     quality, mesh, png16, tiff, mask, preview, report, all, none (default:
//                     ply,png16,tiff,mask,preview). ply-ascii, organised, organised-nan,
//                     normals and quality imply ply; all = every file but
//                     ply-ascii/organised/normals/quality/mesh (a full-size mesh.stl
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

// Writes the set opt asks for into dir (created if missing); appends each
// path written to *written. Stops at the first failure (files already
// written stay, each complete; the failing one leaves nothing).
// Error::Output (a file or the folder cannot be written), Error::BadInput (a
// plane missing or of the wrong type for an output asked for).
Status write_outputs(const ScanResult &r, const OutputOptions &opt, const std::string &dir,
		     std::vector<std::string> *written, OutputSummary *summary = nullptr);

} // namespace fringe
