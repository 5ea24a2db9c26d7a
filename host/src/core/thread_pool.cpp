#include "core/thread_pool.hpp"

namespace fringe {

ThreadPool::ThreadPool(unsigned n) : n_(n ? n : 1)
{
	for (unsigned t = 1; t < n_; t++)
		threads_.emplace_back(&ThreadPool::worker, this, t);
}

ThreadPool::~ThreadPool()
{
	{
		std::lock_guard<std::mutex> l(m_);
		stop_ = true;
	}
	start_.notify_all();
	for (auto &th : threads_)
		th.join();
}

void ThreadPool::worker(unsigned t)
{
	unsigned long seen = 0;
	for (;;) {
		const std::function<void(unsigned)> *fn;
		{
			std::unique_lock<std::mutex> l(m_);
			start_.wait(l, [&] { return stop_ || generation_ != seen; });
			if (stop_)
				return;
			seen = generation_;
			fn = fn_;
		}
		(*fn)(t);
		std::lock_guard<std::mutex> l(m_);
		if (--busy_ == 0)
			done_.notify_one();
	}
}

void ThreadPool::run(const std::function<void(unsigned)> &fn)
{
	std::lock_guard<std::mutex> turn(turn_);
	if (n_ > 1) {
		std::lock_guard<std::mutex> l(m_);
		fn_ = &fn;
		busy_ = n_ - 1;
		generation_++;
	}
	start_.notify_all();
	fn(0);
	if (n_ > 1) {
		std::unique_lock<std::mutex> l(m_);
		done_.wait(l, [&] { return busy_ == 0; });
		fn_ = nullptr;
	}
}

} // namespace fringe
