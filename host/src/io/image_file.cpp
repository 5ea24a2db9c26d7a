#include "io/image_file.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.hpp"
#include "io/height_image.hpp"
#include "io/image_header.hpp"

namespace fringe {

Status write_image(const std::string &path, const cv::Mat &img)
{
	if (img.empty())
		return {Error::Internal, "write_image: empty image for " + path};
	Status s = write_atomic(path, [&](const std::string &tmp) -> Status {
		bool ok = false;
		std::string why;
		try {
			ok = cv::imwrite(tmp, img);
		} catch (const cv::Exception &e) {
			why = e.what();
		}
		if (!ok)
			return {Error::Output, "cannot write " + path + (why.empty() ? "" : ": " + why)};
		return Status::ok();
	});
	if (!s && s.code() != Error::Output)
		s = Status(Error::Output, s.message());
	return s;
}

Status read_file_bytes(const std::string &path, std::string &bytes)
{
	FILE *f = std::fopen(path.c_str(), "rb");
	if (!f)
		return {errno == ENOENT ? Error::NotFound : errno == EACCES ? Error::Permission : Error::BadInput,
			"cannot open " + path + ": " + std::strerror(errno)};
	bytes.clear();
	char buf[65536];
	size_t n;
	while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
		bytes.append(buf, n);
	bool err = std::ferror(f);
	std::fclose(f);
	if (err)
		return {Error::BadInput, "cannot read " + path};
	return Status::ok();
}

} // namespace fringe

namespace fringe {

// A PNG ends with an IEND chunk, a JPEG with an EOI marker; decoders accept
// files cut short and fill the rest, which would be a silently wrong frame.
static bool looks_truncated(const std::string &b)
{
	static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	static const unsigned char png_end[8] = {'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
	if (b.size() >= 8 && std::memcmp(b.data(), png_sig, 8) == 0)
		return b.size() < 20 || std::memcmp(b.data() + b.size() - 8, png_end, 8) != 0;
	if (b.size() >= 2 && uint8_t(b[0]) == 0xff && uint8_t(b[1]) == 0xd8) {
		size_t n = b.size();
		while (n > 2 && b[n - 1] == '\0') // some writers pad after EOI
			n--;
		return n < 4 || uint8_t(b[n - 2]) != 0xff || uint8_t(b[n - 1]) != 0xd9;
	}
	return false;
}

Status read_frame(const std::string &path, cv::Mat &bgr)
{
	std::string bytes;
	Status s = read_file_bytes(path, bytes);
	if (!s)
		return s;
	if (bytes.empty())
		return {Error::BadInput, path + ": empty file"};
	if (looks_truncated(bytes))
		return {Error::BadInput, path + ": truncated image (the file ends before the image does)"};
	if (!(s = image_header_check(bytes)))
		return {Error::BadInput, path + ": " + s.message()};
	cv::Mat img;
	try {
		cv::Mat buf(1, int(bytes.size()), CV_8UC1, const_cast<char *>(bytes.data()));
		img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
	} catch (const cv::Exception &) {
		img.release();
	}
	if (img.empty())
		return {Error::BadInput, path + ": not a readable image (corrupt or unknown format)"};
	if (img.depth() != CV_8U)
		return {Error::BadInput, path + ": " + std::to_string(img.elemSize1() * 8) +
						 "-bit image; frames must be 8-bit RGB"};
	if (img.channels() != 3)
		return {Error::BadInput, path + ": " + std::to_string(img.channels()) +
						 "-channel image; frames must be 3-channel colour (RGB)"};
	bgr = img;
	return Status::ok();
}

} // namespace fringe
