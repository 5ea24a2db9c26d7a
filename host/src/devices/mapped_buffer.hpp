// MappedBuffer: a frame buffer's planes mapped into memory once (RAII).
// Planes that share one dma-buf fd at different offsets share one mapping.
// DmaBufSync brackets CPU access (DMA_BUF_IOCTL_SYNC) on every distinct fd.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/status.hpp"

namespace fringe {

struct PlaneDesc {
	int fd = -1;
	size_t offset = 0, length = 0;
};

class MappedBuffer {
public:
	MappedBuffer() = default;
	~MappedBuffer();
	MappedBuffer(const MappedBuffer &) = delete;
	MappedBuffer &operator=(const MappedBuffer &) = delete;

	// Maps every distinct fd once, read-only (or read-write), covering the
	// whole fd (its lseek size) or at least max(offset + length). Error::Device
	// if a plane lies outside its fd or mmap fails.
	Status map(const std::vector<PlaneDesc> &planes, bool writable = false);
	size_t planes() const { return planes_.size(); }
	uint8_t *plane(size_t i) const { return planes_[i].data; }
	size_t plane_length(size_t i) const { return planes_[i].length; }
	size_t mappings() const { return maps_.size(); }
	// DMA_BUF_IOCTL_SYNC start/end (read, or read+write) on every mapped fd.
	// A plain memory fd (no dma-buf) is accepted: there is nothing to sync.
	Status sync(bool start, bool write = false) const;

private:
	struct Map {
		int fd;
		void *addr;
		size_t size;
	};
	struct Plane {
		uint8_t *data;
		size_t length;
	};
	std::vector<Map> maps_;
	std::vector<Plane> planes_;
	void unmap();
};

} // namespace fringe
