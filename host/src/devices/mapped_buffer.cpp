#include "devices/mapped_buffer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <linux/dma-buf.h>

namespace fringe {

MappedBuffer::~MappedBuffer()
{
	unmap();
}

void MappedBuffer::unmap()
{
	for (const Map &m : maps_)
		munmap(m.addr, m.size);
	maps_.clear();
	planes_.clear();
}

Status MappedBuffer::map(const std::vector<PlaneDesc> &planes, bool writable)
{
	unmap();
	// One mapping per distinct fd, large enough for every plane on it.
	for (const PlaneDesc &p : planes) {
		if (p.fd < 0)
			return {Error::Device, "buffer: plane without a file descriptor"};
		auto it = std::find_if(maps_.begin(), maps_.end(), [&](const Map &m) { return m.fd == p.fd; });
		if (it != maps_.end())
			continue;
		size_t need = 0;
		for (const PlaneDesc &q : planes)
			if (q.fd == p.fd)
				need = std::max(need, q.offset + q.length);
		off_t end = lseek(p.fd, 0, SEEK_END);
		size_t size = end > 0 ? static_cast<size_t>(end) : need;
		if (need > size) {
			unmap();
			return {Error::Device, "buffer: planes need " + std::to_string(need) + " bytes but the buffer has " +
						       std::to_string(size)};
		}
		void *a = mmap(nullptr, size, PROT_READ | (writable ? PROT_WRITE : 0), MAP_SHARED, p.fd, 0);
		if (a == MAP_FAILED) {
			int e = errno;
			unmap();
			return {Error::Device, std::string("buffer: mmap failed: ") + std::strerror(e)};
		}
		maps_.push_back({p.fd, a, size});
	}
	for (const PlaneDesc &p : planes) {
		auto it = std::find_if(maps_.begin(), maps_.end(), [&](const Map &m) { return m.fd == p.fd; });
		planes_.push_back({static_cast<uint8_t *>(it->addr) + p.offset, p.length});
	}
	return Status::ok();
}

Status MappedBuffer::sync(bool start, bool write) const
{
	struct dma_buf_sync s {};
	s.flags = (start ? DMA_BUF_SYNC_START : DMA_BUF_SYNC_END) | (write ? DMA_BUF_SYNC_RW : DMA_BUF_SYNC_READ);
	for (const Map &m : maps_) {
		int r;
		do
			r = ioctl(m.fd, DMA_BUF_IOCTL_SYNC, &s);
		while (r < 0 && (errno == EINTR || errno == EAGAIN));
		if (r < 0 && errno != ENOTTY && errno != EINVAL) // not a dma-buf: nothing to sync
			return {Error::Device, std::string("buffer: DMA-buf sync failed: ") + std::strerror(errno)};
	}
	return Status::ok();
}

} // namespace fringe
