#include "io/image_file.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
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
	size_t dot = path.rfind('.');
	std::vector<uchar> buf;
	bool ok = false;
	std::string why;
	try {
		ok = dot != std::string::npos && cv::imencode(path.substr(dot), img, buf);
	} catch (const cv::Exception &e) {
		why = e.what();
	}
	if (!ok)
		return {Error::Output, "cannot encode " + path + (why.empty() ? "" : ": " + why)};
	return write_atomic_bytes(path, std::string(buf.begin(), buf.end()));
}

static const char *file_kind(mode_t m)
{
	return S_ISDIR(m) ? "a folder" : S_ISFIFO(m) ? "a FIFO (named pipe)" : S_ISCHR(m) ? "a character device"
	       : S_ISBLK(m) ? "a block device" : S_ISSOCK(m) ? "a socket" : "not a regular file";
}

Status read_file_bytes(const std::string &path, std::string &bytes, size_t max_bytes)
{
	// O_NONBLOCK: opening a FIFO must not wait for a writer.
	int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
	if (fd < 0)
		return {errno == ENOENT || errno == ENOTDIR ? Error::NotFound
			: errno == EACCES			   ? Error::Permission
								   : Error::BadInput,
			"cannot open " + path + ": " + std::strerror(errno)};
	struct stat st;
	Status s;
	if (fstat(fd, &st) != 0)
		s = {Error::BadInput, "cannot read " + path + ": " + std::strerror(errno)};
	else if (!S_ISREG(st.st_mode))
		s = {Error::BadInput, path + ": " + file_kind(st.st_mode) + ", not a regular file; refused"};
	else if (uint64_t(st.st_size) > max_bytes)
		s = {Error::BadInput, path + ": " + std::to_string(st.st_size) + " bytes is too large for this file (at most " +
					      std::to_string(max_bytes) + ")"};
	if (!s) {
		close(fd);
		return s;
	}
	bytes.clear();
	bytes.reserve(size_t(st.st_size));
	char buf[65536];
	ssize_t n;
	while ((n = read(fd, buf, sizeof buf)) != 0) {
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0 || bytes.size() + size_t(n) > max_bytes) { // a file growing while read
			int e = n < 0 ? errno : EFBIG;
			close(fd);
			return {Error::BadInput, "cannot read " + path + ": " + std::strerror(e)};
		}
		bytes.append(buf, size_t(n));
	}
	close(fd);
	return Status::ok();
}

Status read_image_file(const std::string &path, int flags, cv::Mat &img)
{
	std::string bytes;
	Status s = read_file_bytes(path, bytes);
	if (!s)
		return s;
	if (!(s = image_header_check(bytes)))
		return {Error::BadInput, path + ": " + s.message()};
	try {
		cv::Mat buf(1, int(bytes.size()), CV_8UC1, const_cast<char *>(bytes.data()));
		img = cv::imdecode(buf, flags);
	} catch (const cv::Exception &) {
		img.release();
	}
	if (img.empty())
		return {Error::BadInput, path + ": not a readable image (corrupt or unknown format)"};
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
	// (Bytes after IEND, which some tools append, are not a truncation.)
	if (b.size() >= 8 && std::memcmp(b.data(), png_sig, 8) == 0)
		return b.size() < 20 || b.rfind(std::string(reinterpret_cast<const char *>(png_end), 8)) == std::string::npos;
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
