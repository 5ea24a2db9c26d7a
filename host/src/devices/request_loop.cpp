#include "devices/request_loop.hpp"

#include <chrono>

namespace fringe {

RequestLoop::RequestLoop(Requeue requeue) : st_(std::make_shared<State>())
{
	st_->requeue = std::move(requeue);
}

RequestLoop::~RequestLoop()
{
	stop();
}

void RequestLoop::start()
{
	std::lock_guard<std::mutex> l(st_->m);
	st_->q.clear();
	st_->running = true;
}

void RequestLoop::stop()
{
	{
		std::lock_guard<std::mutex> l(st_->m);
		st_->running = false;
		st_->q.clear();
	}
	st_->cv.notify_all();
}

void RequestLoop::complete(void *req, bool cancelled)
{
	{
		std::lock_guard<std::mutex> l(st_->m);
		if (!st_->running)
			return; // stopping: libcamera cancels what was queued
		st_->q.emplace_back(req, cancelled);
	}
	st_->cv.notify_one();
}

Status RequestLoop::wait(int timeout_ms, void *&req, bool &cancelled)
{
	std::unique_lock<std::mutex> l(st_->m);
	bool got = st_->cv.wait_for(l, std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms),
				    [&] { return !st_->running || !st_->q.empty(); });
	if (!st_->running)
		return {Error::Device, "camera: capture stopped"};
	if (!got)
		return {Error::Timeout, "camera: no frame within " + std::to_string(timeout_ms) + " ms"};
	req = st_->q.front().first;
	cancelled = st_->q.front().second;
	st_->q.pop_front();
	return Status::ok();
}

int RequestLoop::requeue_locked(State &st, void *req)
{
	if (!st.running || !st.requeue)
		return 0;
	int r = st.requeue(req);
	if (r < 0)
		st.lost++;
	return r;
}

int RequestLoop::requeue(void *req)
{
	std::lock_guard<std::mutex> l(st_->m);
	return requeue_locked(*st_, req);
}

std::shared_ptr<void> RequestLoop::hold(void *req, std::function<void()> before, std::shared_ptr<void> keep)
{
	std::shared_ptr<State> st = st_;
	{
		std::lock_guard<std::mutex> l(st->m);
		st->held++;
	}
	// The deleter owns copies of the state and of `keep`, so it is safe after
	// the loop (and the camera) are gone.
	return std::shared_ptr<void>(req, [st, before = std::move(before), keep = std::move(keep)](void *r) {
		if (before)
			before();
		std::lock_guard<std::mutex> l(st->m);
		st->held--;
		requeue_locked(*st, r);
	});
}

bool RequestLoop::running() const
{
	std::lock_guard<std::mutex> l(st_->m);
	return st_->running;
}

unsigned RequestLoop::held() const
{
	std::lock_guard<std::mutex> l(st_->m);
	return st_->held;
}

unsigned RequestLoop::lost() const
{
	std::lock_guard<std::mutex> l(st_->m);
	return st_->lost;
}

} // namespace fringe
