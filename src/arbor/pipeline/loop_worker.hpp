#pragma once
// Loop closure beside the front end: a LoopCloser on a thread of its own behind a narrow queue
// (keyframe jobs in, outcomes out, both in keyframe order), as LeGO-LOAM and LIO-SAM run theirs.
// A second, light thread prepares each job as it comes (LoopCloser::prepare: the keyframe cloud
// and the descriptor), so that jobs queued behind a long verification hold a compact cloud, not a
// whole scan.
// The scan thread never runs detection, registration or the pose graph; it only hands over a job
// and picks up outcomes. Since the closer's outcomes depend on the jobs alone, the outcomes are
// the same whether they were computed on the worker thread or inline (background = false), and
// whatever the timing: what may depend on timing is only *when* the caller picks them up.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "arbor/pipeline/loop_closer.hpp"

namespace arbor::pipeline {

class LoopWorker {
 public:
  /// background: run the closer on its own thread; else each submit() runs it inline.
  LoopWorker(const SlamConfig& config, bool background);
  ~LoopWorker();  ///< stops the thread; jobs still queued are dropped
  LoopWorker(const LoopWorker&) = delete;
  LoopWorker& operator=(const LoopWorker&) = delete;

  /// Queues a keyframe (keyframe order). Never waits for loop closure.
  void submit(LoopJob job);
  /// The next outcome in keyframe order when it is ready, without waiting.
  std::optional<LoopOutcome> poll();
  /// The next outcome in keyframe order, waiting for it (std::logic_error when none is pending).
  /// Rethrows what the closer threw on its thread.
  LoopOutcome next();
  /// Outcomes submitted but not yet taken by poll() or next().
  std::size_t pending() const;

  /// Waits until every job is processed, then runs the closer's final optimisation (on the calling
  /// thread: the worker is idle). The outcomes not yet taken stay queued.
  std::vector<Eigen::Isometry3d> finish(std::vector<std::string>& warnings);
  /// The closer's graph and counters: they wait until the queue is empty, so that what they return is
  /// not being written.
  const backend::PoseGraph& graph() const;
  std::size_t optimizations() const;

 private:
  /// One thread's loop: the next job of `in`, `work` on it outside the lock (it returns what hands
  /// the result over, run under the lock), or the failure recorded for the caller.
  template <typename Work>
  void run_stage(std::deque<LoopJob>& in, bool& busy, const Work& work);
  void run_prepare();
  void run_close();
  void wait_idle() const;
  void rethrow_failure();

  LoopCloser closer_;
  bool background_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::deque<LoopJob> jobs_;      ///< submitted, to prepare
  std::deque<LoopJob> prepared_;  ///< to close
  std::deque<LoopOutcome> done_;
  std::size_t submitted_ = 0, taken_ = 0;
  bool preparing_ = false, closing_ = false, stop_ = false;
  std::exception_ptr failure_;
  std::thread prepare_thread_, close_thread_;
};

}  // namespace arbor::pipeline
