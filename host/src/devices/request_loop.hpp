// RequestLoop: the capture request life cycle, independent of libcamera so it
// can be tested against a fake producer.
//
//   camera thread:  complete(req)  -> only posts to the queue
//   session thread: wait(timeout)  -> the next completed request
//                   hold(req)      -> a handle; when the last copy goes, the
//                                     request is requeued (if still running)
//   stop()          -> no more requeues; waiters wake with Error::Device
//
// The loop's state is shared with the holds, so a Frame that outlives the
// camera object is still safe to drop (it just does not requeue).
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>

#include "core/status.hpp"

namespace fringe {

class RequestLoop {
public:
	// requeue(req) gives a request back to the camera; it returns < 0 on
	// failure (the request is then lost and counted in lost()).
	using Requeue = std::function<int(void *req)>;
	explicit RequestLoop(Requeue requeue);
	~RequestLoop();

	void start();   // running, queue cleared
	void stop();    // not running; waiters wake; outstanding holds will not requeue

	// The completion slot (any thread): posts and returns.
	void complete(void *req, bool cancelled);

	// Waits up to timeout_ms for the next completed request. Error::Timeout,
	// or Error::Device when stopped (or stopping).
	Status wait(int timeout_ms, void *&req, bool &cancelled);

	// A handle that requeues req when its last copy is destroyed. before()
	// runs first (for example the end of a DMA-buf CPU access); keep is held
	// until then (for example the buffer mappings).
	std::shared_ptr<void> hold(void *req, std::function<void()> before = nullptr,
				   std::shared_ptr<void> keep = nullptr);
	// Requeues at once (a dropped or cancelled request). Returns the requeue result.
	int requeue(void *req);

	bool running() const;
	unsigned held() const;    // holds not yet released
	unsigned lost() const;    // requeues that failed

private:
	struct State {
		mutable std::mutex m;
		std::condition_variable cv;
		std::deque<std::pair<void *, bool>> q;
		bool running = false;
		unsigned held = 0, lost = 0;
		Requeue requeue;
	};
	static int requeue_locked(State &st, void *req);
	std::shared_ptr<State> st_;
};

} // namespace fringe
