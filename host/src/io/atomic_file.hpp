// Output files and result folders as a whole. Every file the product writes
// goes through here: a reader (or the next run) sees the old content or the
// new, never a mix or a partial file, whatever happens to the process.
//
// Temporary names are .<name>.tmp-<pid>-<random hex> beside the target, made
// with O_CREAT|O_EXCL|O_NOFOLLOW (a file or symlink planted under the name
// makes the create fail, it is never followed or overwritten). Leftovers of
// dead processes (SIGKILL, power loss) are removed by the next write into the
// same folder (remove_stale_temps).
#pragma once

#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe {

// Creates dir and its parents if missing (mode 0755, less the umask).
// Error::Output if it cannot, or if dir is not a folder.
Status ensure_dir(const std::string &dir);

// Writes bytes into a new temporary file beside path, fsyncs it, renames it
// over path and fsyncs the folder. On any failure (or a SIGINT/SIGTERM
// before the rename: Error::Interrupted) the temporary file is removed and
// path is untouched. Error::Output (Error::Permission for EACCES).
Status write_atomic_bytes(const std::string &path, const std::string &bytes);

// Removes the temporary files and folders of processes that no longer run
// from dir (only entries of this user; symlinks are removed, not followed).
// Returns how many were removed.
int remove_stale_temps(const std::string &dir);

// One result (a frame's set of files) built in a private folder and
// published as a unit:
//     ResultDir rd;
//     Status s = rd.open("out/frame");               // private .frame.tmp-... (0700)
//     s = write_height_png(rd.path("height.png"), ...); // any writer, any file name
//     s = rd.publish("frame.png", frame_crc, &files);   // summary.json last, then one rename
// publish() writes the manifest summary.json (kResultFormat, the frame's name
// and CRC-32, every file's name, size and CRC-32), fsyncs, and renames the
// folder onto the target: rename(2) for a new target, renameat2
// RENAME_EXCHANGE for an existing one, whose old set is then removed. A
// ResultDir destroyed unpublished removes its private folder.
//
// An existing target is replaced only if it is an empty folder or a result
// (its summary.json names kResultFormat); a symlink, a file or a folder of
// other files is refused (Error::Output) and left alone.
class ResultDir {
public:
	static constexpr const char *kManifest = "summary.json";
	static constexpr const char *kResultFormat = "fringe-result";

	ResultDir() = default;
	ResultDir(const ResultDir &) = delete;
	ResultDir &operator=(const ResultDir &) = delete;
	~ResultDir() { discard(); }

	Status open(const std::string &target);
	// A file inside the private folder (valid between open and publish).
	std::string path(const std::string &name) const { return tmp_ + "/" + name; }
	const std::string &dir() const { return tmp_; }
	const std::string &target() const { return target_; }
	// files (if given) receives target/<name> of every file published.
	Status publish(const std::string &frame, uint32_t frame_crc32, std::vector<std::string> *files);
	// Removes the private folder (nothing published).
	void discard();

private:
	std::string target_, tmp_;
	unsigned mode_ = 0755; // the published folder's mode (0755 less the umask)
};

// CRC-32 (zlib's, as Python's zlib.crc32) of n bytes, continuing from crc.
uint32_t crc32_bytes(const void *data, size_t n, uint32_t crc = 0);

} // namespace fringe
