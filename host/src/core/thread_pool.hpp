// ThreadPool: a fixed set of worker threads, made once and kept (a frame's
// decode must not pay for creating threads). run(fn) calls fn(0) .. fn(n-1),
// fn(0) on the calling thread, and returns when every call has returned.
// Calls of run() from several threads take turns, so a pool may be shared.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fringe {

class ThreadPool {
public:
	explicit ThreadPool(unsigned n); // n >= 1 parts; n - 1 worker threads
	~ThreadPool();
	ThreadPool(const ThreadPool &) = delete;
	ThreadPool &operator=(const ThreadPool &) = delete;
	unsigned size() const { return n_; }
	void run(const std::function<void(unsigned)> &fn);

private:
	void worker(unsigned t);
	unsigned n_;
	std::vector<std::thread> threads_;
	std::mutex turn_;                 // one run() at a time
	std::mutex m_;                    // guards what follows
	std::condition_variable start_, done_;
	const std::function<void(unsigned)> *fn_ = nullptr;
	unsigned long generation_ = 0;    // counts runs; a worker starts on a new value
	unsigned busy_ = 0;               // workers still in this run's fn
	bool stop_ = false;
};

} // namespace fringe
