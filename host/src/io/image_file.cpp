#include "io/image_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.hpp"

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
