#include "sphheat/io/file_queue.hpp"

#include <memory>
#include <utility>

#include <csignal>
#include <pthread.h>

#include "sphheat/io/atomic.hpp"

namespace sphheat {

FileQueue::FileQueue(std::size_t max_pending) : max_pending_(max_pending > 0 ? max_pending : 1), thread_([this] { run(); }) {}

FileQueue::~FileQueue() {
    {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return jobs_.empty() && !busy_; });
        stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

void FileQueue::rethrow_locked(std::unique_lock<std::mutex>&) {
    if (!error_) return;
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
}

void FileQueue::write(std::string path, std::function<std::string()> make) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return jobs_.size() < max_pending_ || error_; });
    rethrow_locked(lock);
    jobs_.push_back(Job{std::move(path), std::move(make)});
    lock.unlock();
    changed_.notify_all();
}

void FileQueue::write(std::string path, std::string content) {
    auto shared = std::make_shared<std::string>(std::move(content));
    write(std::move(path), std::function<std::string()>([shared] { return std::move(*shared); }));
}

void FileQueue::drain() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || error_; });
    rethrow_locked(lock);
}

void FileQueue::check() {
    std::unique_lock<std::mutex> lock(mutex_);
    rethrow_locked(lock);
}

void FileQueue::run() {
    // Stop signals belong to the stepping thread (cpp/app installs their handlers).
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &stop, nullptr);
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        changed_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // stop_ and nothing left
        Job job = std::move(jobs_.front());
        jobs_.pop_front();
        busy_ = true;
        lock.unlock();
        changed_.notify_all();  // a place in the queue is free
        std::exception_ptr failed;
        try {
            write_file_atomically(job.path, job.make());
        } catch (...) {
            failed = std::current_exception();
        }
        lock.lock();
        busy_ = false;
        if (failed) {
            if (!error_) error_ = failed;
            jobs_.clear();  // what follows a failed file is not written
        }
        changed_.notify_all();
    }
}

}  // namespace sphheat
