#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fringe {

Status ensure_dir(const std::string &dir)
{
	if (dir.empty())
		return Status::ok();
	std::string part;
	for (size_t i = 0; i <= dir.size(); i++) {
		if (i == dir.size() || dir[i] == '/') {
			part = dir.substr(0, i);
			if (!part.empty() && mkdir(part.c_str(), 0777) != 0 && errno != EEXIST)
				return {Error::Output, "cannot create folder " + part + ": " + std::strerror(errno)};
		}
	}
	struct stat st;
	if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
		return {Error::Output, dir + " is not a folder"};
	return Status::ok();
}

static Status fsync_path(const std::string &p)
{
	int fd = open(p.c_str(), O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return {Error::Output, "cannot reopen " + p + ": " + std::strerror(errno)};
	int r = fsync(fd);
	int e = errno;
	close(fd);
	if (r != 0)
		return {Error::Output, "cannot flush " + p + ": " + std::strerror(e)};
	return Status::ok();
}

Status write_atomic(const std::string &path, const std::function<Status(const std::string &tmp)> &write)
{
	size_t slash = path.rfind('/');
	std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
	std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
	// Keep the extension last: image writers pick the format from it.
	size_t dot = base.rfind('.');
	std::string stem = dot == std::string::npos ? base : base.substr(0, dot);
	std::string ext = dot == std::string::npos ? "" : base.substr(dot);
	std::string tmp = dir + "/." + stem + ".tmp" + std::to_string(getpid()) + ext;
	Status s = write(tmp);
	if (s.is_ok())
		s = fsync_path(tmp);
	if (s.is_ok() && std::rename(tmp.c_str(), path.c_str()) != 0)
		s = {Error::Output, "cannot write " + path + ": " + std::strerror(errno)};
	if (!s.is_ok())
		std::remove(tmp.c_str());
	return s;
}

Status write_atomic_bytes(const std::string &path, const std::string &bytes)
{
	return write_atomic(path, [&](const std::string &tmp) -> Status {
		FILE *f = std::fopen(tmp.c_str(), "wb");
		if (!f)
			return {errno == EACCES ? Error::Permission : Error::Output,
				"cannot write " + tmp + ": " + std::strerror(errno)};
		size_t n = std::fwrite(bytes.data(), 1, bytes.size(), f);
		int e = errno;
		if (std::fclose(f) != 0 || n != bytes.size())
			return {Error::Output, "cannot write " + tmp + ": " + std::strerror(n != bytes.size() ? e : errno)};
		return Status::ok();
	});
}

} // namespace fringe
