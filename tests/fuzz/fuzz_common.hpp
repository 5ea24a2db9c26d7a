// Shared by the host fuzz targets whose loader reads a path: a private
// temporary folder (made once per process, removed at exit) and a writer that
// puts the input bytes into a file there.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace fuzz {

inline const std::string &tmp_dir()
{
	static std::string dir = [] {
		char t[] = "/tmp/fringe-fuzz-XXXXXX";
		if (!mkdtemp(t))
			abort();
		std::string d = t;
		static std::string rm = "rm -rf '" + d + "'";
		std::atexit([] { (void)!std::system(rm.c_str()); });
		return d;
	}();
	return dir;
}

// Writes the bytes to tmp_dir()/name and returns the path.
inline std::string write_tmp(const std::string &name, const uint8_t *data, size_t size)
{
	std::string path = tmp_dir() + "/" + name;
	FILE *f = std::fopen(path.c_str(), "wb");
	if (!f)
		abort();
	if (size && std::fwrite(data, 1, size, f) != size)
		abort();
	std::fclose(f);
	return path;
}

} // namespace fuzz
