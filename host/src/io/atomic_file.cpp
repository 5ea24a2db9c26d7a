#include "io/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <dirent.h>
#include <fcntl.h>
#include <ftw.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "core/interrupt.hpp"
#include "core/json.hpp"

namespace fringe {

namespace {

std::string err(int e) { return std::strerror(e); }

Status io_error(const std::string &what, int e)
{
	return {e == EACCES || e == EPERM ? Error::Permission : Error::Output, what + ": " + err(e)};
}

void split_path(const std::string &path, std::string &dir, std::string &base)
{
	size_t slash = path.rfind('/');
	dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
	base = slash == std::string::npos ? path : path.substr(slash + 1);
}

// .<base>.tmp-<pid>- : the prefix of every temporary name of this process.
std::string temp_prefix(const std::string &base) { return "." + base + ".tmp-" + std::to_string(getpid()) + "-"; }

std::string random_hex()
{
	uint64_t r = 0;
	if (getrandom(&r, sizeof r, GRND_NONBLOCK) != ssize_t(sizeof r)) { // not seeded yet: time and a counter
		static unsigned n = 0;
		timespec ts;
		clock_gettime(CLOCK_MONOTONIC, &ts);
		r = uint64_t(ts.tv_nsec) * 0x9e3779b97f4a7c15ull ^ uint64_t(ts.tv_sec) ^ (uint64_t(++n) << 40);
	}
	char b[17];
	std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(r));
	return b;
}

Status write_all(int fd, const std::string &bytes, const std::string &what)
{
	size_t off = 0;
	while (off < bytes.size()) {
		ssize_t n = ::write(fd, bytes.data() + off, std::min<size_t>(bytes.size() - off, size_t(1) << 30));
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			return io_error("cannot write " + what, n < 0 ? errno : ENOSPC);
		off += size_t(n);
	}
	return Status::ok();
}

Status fsync_dir(const std::string &dir)
{
	int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		return io_error("cannot open folder " + dir, errno);
	int r = fsync(fd), e = errno;
	close(fd);
	// Some file systems cannot flush a folder (EINVAL); the rename stands.
	if (r != 0 && e != EINVAL)
		return io_error("cannot flush folder " + dir, e);
	return Status::ok();
}

int remove_entry(const char *p, const struct stat *, int type, FTW *)
{
	if (type == FTW_DP)
		return rmdir(p) == 0 || errno == ENOENT ? 0 : -1;
	return unlink(p) == 0 || errno == ENOENT ? 0 : -1;
}

// Removes p and, for a real folder, everything below it; symlinks are
// removed themselves, never followed; other file systems are not entered.
void remove_tree(const std::string &p)
{
	struct stat st;
	if (lstat(p.c_str(), &st) != 0)
		return;
	if (!S_ISDIR(st.st_mode)) {
		unlink(p.c_str());
		return;
	}
	nftw(p.c_str(), remove_entry, 16, FTW_DEPTH | FTW_PHYS | FTW_MOUNT);
}

// The pid in a temporary name (.<base>.tmp-<pid>-<hex>, and the older
// .<stem>.tmp<pid>.<ext>), or 0 if name is not one.
long temp_pid(const char *name)
{
	if (name[0] != '.')
		return 0;
	const char *t = std::strstr(name, ".tmp");
	if (!t)
		return 0;
	const char *p = t + 4;
	if (*p == '-')
		p++;
	long pid = 0;
	const char *d = p;
	while (*p >= '0' && *p <= '9' && pid < 100000000)
		pid = pid * 10 + (*p++ - '0');
	if (p == d || (*p != '-' && *p != '.' && *p != '\0'))
		return 0;
	return pid;
}

bool manifest_is_ours(const std::string &dir)
{
	int fd = ::open((dir + "/" + ResultDir::kManifest).c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
	if (fd < 0)
		return false;
	struct stat st;
	char head[128] = {0};
	ssize_t n = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? read(fd, head, sizeof head - 1) : -1;
	close(fd);
	return n > 0 && std::strstr(head, (std::string("\"format\":\"") + ResultDir::kResultFormat + "\"").c_str());
}

bool folder_is_empty(const std::string &dir)
{
	DIR *d = opendir(dir.c_str());
	if (!d)
		return false;
	bool empty = true;
	while (dirent *e = readdir(d))
		if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0)
			empty = false;
	closedir(d);
	return empty;
}

unsigned umask_now()
{
	mode_t m = umask(022);
	umask(m);
	return unsigned(m);
}

} // namespace

uint32_t crc32_bytes(const void *data, size_t n, uint32_t crc)
{
	const Bytef *p = static_cast<const Bytef *>(data);
	while (n > 0) {
		uInt k = uInt(std::min<size_t>(n, 1u << 30));
		crc = uint32_t(crc32(crc, p, k));
		p += k;
		n -= k;
	}
	return crc;
}

Status ensure_dir(const std::string &dir)
{
	if (dir.empty())
		return Status::ok();
	for (size_t i = 1; i <= dir.size(); i++) {
		if (i == dir.size() || dir[i] == '/') {
			std::string part = dir.substr(0, i);
			if (mkdir(part.c_str(), 0755) != 0 && errno != EEXIST)
				return io_error("cannot create folder " + part, errno);
		}
	}
	struct stat st;
	if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
		return {Error::Output, dir + " is not a folder"};
	return Status::ok();
}

int remove_stale_temps(const std::string &dir)
{
	DIR *d = opendir(dir.empty() ? "." : dir.c_str());
	if (!d)
		return 0;
	std::vector<std::string> stale;
	const uid_t me = geteuid();
	while (dirent *e = readdir(d)) {
		long pid = temp_pid(e->d_name);
		if (pid <= 0 || pid == long(getpid()) || kill(pid_t(pid), 0) == 0 || errno != ESRCH)
			continue;
		std::string p = dir + "/" + e->d_name;
		struct stat st;
		if (lstat(p.c_str(), &st) == 0 && st.st_uid == me)
			stale.push_back(p);
	}
	closedir(d);
	for (const std::string &p : stale)
		remove_tree(p);
	return int(stale.size());
}

Status write_atomic_bytes(const std::string &path, const std::string &bytes)
{
	Status s = check_stop(("before writing " + path).c_str());
	if (!s)
		return s;
	std::string dir, base;
	split_path(path, dir, base);
	if (base.empty() || base == "." || base == "..")
		return {Error::Output, "cannot write " + path + ": not a file name"};
	remove_stale_temps(dir);
	std::string tmp;
	int fd = -1;
	for (int tries = 0; fd < 0 && tries < 16; tries++) {
		tmp = dir + "/" + temp_prefix(base) + random_hex();
		fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
		if (fd < 0 && errno != EEXIST)
			return io_error("cannot write " + path, errno);
	}
	if (fd < 0)
		return {Error::Output, "cannot write " + path + ": no free temporary name"};
	s = write_all(fd, bytes, path);
	if (s && fsync(fd) != 0)
		s = io_error("cannot flush " + path, errno);
	if (close(fd) != 0 && s)
		s = io_error("cannot write " + path, errno);
	if (s)
		s = check_stop(("before replacing " + path).c_str());
	if (s && std::rename(tmp.c_str(), path.c_str()) != 0)
		s = io_error("cannot write " + path, errno);
	if (!s) {
		unlink(tmp.c_str());
		return s;
	}
	return fsync_dir(dir);
}

Status ResultDir::open(const std::string &target)
{
	discard();
	std::string t = target;
	while (t.size() > 1 && t.back() == '/')
		t.pop_back();
	std::string dir, base;
	split_path(t, dir, base);
	if (base.empty() || base == "." || base == "..")
		return {Error::Output, "result folder '" + target + "': name the folder itself (not '.', '..' or '/')"};
	Status s = check_stop(("before writing " + t).c_str());
	if (!s || !(s = ensure_dir(dir)))
		return s;
	struct stat st;
	if (lstat(t.c_str(), &st) == 0) {
		if (S_ISLNK(st.st_mode))
			return {Error::Output, t + " is a symbolic link: not followed, not replaced (remove it or choose another --out)"};
		if (!S_ISDIR(st.st_mode))
			return {Error::Output, t + " exists and is not a folder"};
		if (!folder_is_empty(t) && !manifest_is_ours(t))
			return {Error::Output, t + " holds files that are not a fringe result (no " + std::string(kManifest) +
						       "): not replaced (empty it or choose another --out)"};
	} else if (errno != ENOENT) {
		return io_error("cannot look at " + t, errno);
	}
	remove_stale_temps(dir);
	std::string tmpl = dir + "/" + temp_prefix(base) + "XXXXXX";
	std::vector<char> buf(tmpl.begin(), tmpl.end());
	buf.push_back('\0');
	if (!mkdtemp(buf.data())) // mode 0700: nobody else can plant a file in it
		return io_error("cannot create a folder beside " + t, errno);
	target_ = t;
	tmp_ = buf.data();
	mode_ = 0755 & ~umask_now();
	return Status::ok();
}

void ResultDir::discard()
{
	if (!tmp_.empty())
		remove_tree(tmp_);
	tmp_.clear();
}

Status ResultDir::publish(const std::string &frame, uint32_t frame_crc32, std::vector<std::string> *files)
{
	if (tmp_.empty())
		return {Error::Internal, "ResultDir::publish without open"};
	std::vector<std::string> names;
	DIR *d = opendir(tmp_.c_str());
	if (!d)
		return io_error("cannot list " + tmp_, errno);
	while (dirent *e = readdir(d))
		if (e->d_name[0] != '.' && std::strcmp(e->d_name, kManifest) != 0)
			names.push_back(e->d_name);
	closedir(d);
	std::sort(names.begin(), names.end());
	char hex[9];
	std::snprintf(hex, sizeof hex, "%08x", frame_crc32);
	Json j;
	j.begin_object().str("format", kResultFormat).integer("version", 1).str("frame", frame).str("frame_crc32", hex);
	j.begin_array("files");
	for (const std::string &n : names) {
		std::string p = path(n);
		int fd = ::open(p.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
		if (fd < 0)
			return io_error("cannot read back " + p, errno);
		uint32_t crc = 0;
		long long size = 0;
		char b[1 << 16];
		ssize_t r;
		while ((r = read(fd, b, sizeof b)) > 0 || (r < 0 && errno == EINTR)) {
			if (r > 0) {
				crc = crc32_bytes(b, size_t(r), crc);
				size += r;
			}
		}
		int e = errno;
		close(fd);
		if (r < 0)
			return io_error("cannot read back " + p, e);
		std::snprintf(hex, sizeof hex, "%08x", crc);
		j.begin_object().str("name", n).integer("bytes", size).str("crc32", hex).end_object();
	}
	j.end_array().end_object();
	Status s = write_atomic_bytes(path(kManifest), j.text() + "\n");
	if (!s)
		return s;
	if (chmod(tmp_.c_str(), mode_) != 0)
		return io_error("cannot set the mode of " + tmp_, errno);
	if (!(s = fsync_dir(tmp_)) || !(s = check_stop(("before publishing " + target_).c_str())))
		return s;
	std::string dir, base;
	split_path(target_, dir, base);
	struct stat st;
	if (lstat(target_.c_str(), &st) != 0) {
		if (std::rename(tmp_.c_str(), target_.c_str()) != 0)
			return io_error("cannot publish " + target_, errno);
	} else {
		// The old set takes the private name and is removed.
		if (renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
			if (errno != EINVAL && errno != ENOSYS)
				return io_error("cannot publish " + target_, errno);
			// No exchange on this file system: the old set moves aside
			// first; a reader may find no folder for a moment, never a mix.
			std::string old = dir + "/" + temp_prefix(base) + random_hex();
			if (std::rename(target_.c_str(), old.c_str()) != 0)
				return io_error("cannot publish " + target_, errno);
			if (std::rename(tmp_.c_str(), target_.c_str()) != 0) {
				int e = errno;
				std::rename(old.c_str(), target_.c_str());
				return io_error("cannot publish " + target_, e);
			}
			tmp_ = old;
		}
		remove_tree(tmp_);
	}
	tmp_.clear();
	if (files) {
		for (const std::string &n : names)
			files->push_back(target_ + "/" + n);
		files->push_back(target_ + "/" + kManifest);
	}
	return fsync_dir(dir);
}

} // namespace fringe
