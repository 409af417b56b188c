#include "arbor/pipeline/loop_worker.hpp"

#include <functional>
#include <memory>
#include <stdexcept>
#include <utility>

namespace arbor::pipeline {

namespace {

SlamConfig loop_thread_config(SlamConfig c, bool background) {
  if (!background) return c;
  const int n = c.schedule.background_threads;
  c.ndt_icp.ndt.threads = c.ndt_icp.icp.threads = c.lego_icp.icp.threads = n;
  return c;
}

}  // namespace

LoopWorker::LoopWorker(const SlamConfig& config, bool background)
    : closer_(loop_thread_config(config, background)), background_(background) {
  if (background_) {
    prepare_thread_ = std::thread([this] { run_prepare(); });
    close_thread_ = std::thread([this] { run_close(); });
  }
}

LoopWorker::~LoopWorker() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (prepare_thread_.joinable()) prepare_thread_.join();
  if (close_thread_.joinable()) close_thread_.join();
}

void LoopWorker::submit(LoopJob job) {
  ++submitted_;
  if (!background_) {
    LoopOutcome out = closer_.process(std::move(job));
    const std::lock_guard<std::mutex> lock(mutex_);
    done_.push_back(std::move(out));
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  changed_.notify_all();
}

template <typename Work>
void LoopWorker::run_stage(std::deque<LoopJob>& in, bool& busy, const Work& work) {
  for (;;) {
    LoopJob job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || (!in.empty() && !failure_); });
      if (stop_) return;
      job = std::move(in.front());
      in.pop_front();
      busy = true;
    }
    std::exception_ptr failure;
    std::function<void()> hand_over;  // runs under the lock
    try {
      hand_over = work(job);
    } catch (...) {
      failure = std::current_exception();
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (failure)
        failure_ = failure;
      else
        hand_over();
      busy = false;
    }
    changed_.notify_all();
  }
}

void LoopWorker::run_prepare() {
  run_stage(jobs_, preparing_, [this](LoopJob& job) -> std::function<void()> {
    closer_.prepare(job);
    return [this, &job] { prepared_.push_back(std::move(job)); };
  });
}

void LoopWorker::run_close() {
  run_stage(prepared_, closing_, [this](LoopJob& job) -> std::function<void()> {
    auto out = std::make_shared<LoopOutcome>(closer_.process(std::move(job)));
    return [this, out] { done_.push_back(std::move(*out)); };
  });
}

void LoopWorker::rethrow_failure() {
  // With the lock held by the caller.
  if (failure_ && done_.empty()) std::rethrow_exception(failure_);
}

std::optional<LoopOutcome> LoopWorker::poll() {
  const std::lock_guard<std::mutex> lock(mutex_);
  rethrow_failure();
  if (done_.empty()) return std::nullopt;
  LoopOutcome out = std::move(done_.front());
  done_.pop_front();
  ++taken_;
  return out;
}

LoopOutcome LoopWorker::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (taken_ == submitted_) throw std::logic_error("LoopWorker::next: no job pending");
  changed_.wait(lock, [this] { return !done_.empty() || failure_; });
  rethrow_failure();
  LoopOutcome out = std::move(done_.front());
  done_.pop_front();
  ++taken_;
  return out;
}

std::size_t LoopWorker::pending() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return submitted_ - taken_;
}

void LoopWorker::wait_idle() const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(
      lock, [this] { return (jobs_.empty() && prepared_.empty() && !preparing_ && !closing_) || failure_; });
  if (failure_) std::rethrow_exception(failure_);
}

std::vector<Eigen::Isometry3d> LoopWorker::finish(std::vector<std::string>& warnings) {
  wait_idle();
  return closer_.finish(warnings);
}

const backend::PoseGraph& LoopWorker::graph() const {
  wait_idle();
  return closer_.graph();
}

std::size_t LoopWorker::optimizations() const {
  wait_idle();
  return closer_.optimizations();
}

}  // namespace arbor::pipeline
