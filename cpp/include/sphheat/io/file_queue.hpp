#pragma once
/// \file file_queue.hpp
/// Output files written by one background thread, in order, so that a run steps on while its
/// outputs are encoded, written and fsync-ed (write_file_atomically) behind it.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace sphheat {

/// A first-in first-out queue of whole-file atomic writes, carried out by one thread of its own.
/// Files land in the order they were queued (a later file is never on disk before an earlier
/// one), each atomically, so a run killed at any point leaves what a synchronous run would have
/// left at some earlier point. The contents may be made on the writer thread (a `make` function
/// that owns copies of its data), so that encoding also leaves the stepping threads.
///
/// At most `max_pending` jobs wait: a further write() blocks until one is done, which bounds the
/// memory of queued documents. A failed write (std::runtime_error from write_file_atomically, or
/// anything `make` throws) is rethrown by the next write() or by drain(); the jobs queued after it
/// are dropped. The destructor waits for the queued jobs and swallows their errors: call drain()
/// to see them. The writer thread blocks SIGINT, SIGTERM and SIGHUP, so that a stop signal reaches
/// the stepping thread (and never interrupts a write with EINTR).
class FileQueue {
public:
    explicit FileQueue(std::size_t max_pending = 4);
    ~FileQueue();
    FileQueue(const FileQueue&) = delete;
    FileQueue& operator=(const FileQueue&) = delete;

    /// Queues write_file_atomically(path, content).
    void write(std::string path, std::string content);
    /// Queues write_file_atomically(path, make()), make() called on the writer thread.
    void write(std::string path, std::function<std::string()> make);
    /// Waits until every queued file is written. \throws what the first failed job threw.
    void drain();
    /// Does not wait: \throws what a failed job threw, if one has failed (a run calls it every
    /// step, so that a full disk stops the run at once, not at its next output).
    void check();

private:
    struct Job {
        std::string path;
        std::function<std::string()> make;
    };
    void run();
    void rethrow_locked(std::unique_lock<std::mutex>& lock);

    std::size_t max_pending_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<Job> jobs_;
    bool busy_ = false, stop_ = false;
    std::exception_ptr error_;
    std::thread thread_;
};

}  // namespace sphheat
