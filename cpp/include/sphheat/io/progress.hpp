#pragma once
/// \file progress.hpp
/// The progress line of a run (`sphheat run` and Python's advance(progress=True)): rewritten in
/// place on a terminal at most every 0.2 s, a plain line every 10 % otherwise, on stdout.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace sphheat {

/// Prints "step k/n  t = ..  dt = ..  steps/s  s left" lines for a run of known step count
/// (update), or with the share of [origin, t_end] done for adaptive steps (update_adaptive).
class Progress {
public:
    /// Steps are counted from `first` (the restart step of a resumed run) for the rate.
    Progress(bool quiet, long total, long first = 0)
        : quiet_(quiet), tty_(::isatty(::fileno(stdout)) != 0), total_(total), first_(first), start_(clock::now()) {}
    /// After step `step` of total_ (of length dt, ending at t).
    void update(long step, double t, double dt) {
        if (quiet_ || total_ <= 0) return;
        const double elapsed = std::chrono::duration<double>(clock::now() - start_).count();
        const bool last = step >= total_;
        if (tty_) {
            if (!last && elapsed - shown_ < 0.2) return;
        } else {
            const long decile = 10 * step / total_;
            if (!last && decile == last_decile_) return;
            last_decile_ = decile;
        }
        shown_ = elapsed;
        const double rate = static_cast<double>(step - first_) / std::max(elapsed, 1e-9);
        const double left = (total_ - step) / std::max(rate, 1e-9);
        std::printf("%sstep %ld/%ld  t = %.6g  dt = %.3g  %.1f steps/s  %.1f s left%s", tty_ ? "\r" : "", step, total_, t, dt, rate, left,
                    tty_ ? "   " : "\n");
        if (tty_ && last) std::printf("\n");
        std::fflush(stdout);
    }

    /// Adaptive steps: no step count is known ahead, so the share of [origin, t_end] done counts.
    void update_adaptive(long step, double t, double dt, long rejected, double origin, double t_end) {
        if (quiet_) return;
        const double elapsed = std::chrono::duration<double>(clock::now() - start_).count();
        const bool last = t >= t_end;
        const double share = std::clamp((t - origin) / (t_end - origin), 0.0, 1.0);
        if (tty_) {
            if (!last && elapsed - shown_ < 0.2) return;
        } else {
            const long decile = static_cast<long>(10.0 * share);
            if (!last && decile == last_decile_) return;
            last_decile_ = decile;
        }
        shown_ = elapsed;
        if (share0_ < 0.0) share0_ = share;
        const double rate = static_cast<double>(step - first_) / std::max(elapsed, 1e-9);
        const double left = share > share0_ ? elapsed * (1.0 - share) / (share - share0_) : 0.0;
        std::printf("%sstep %ld  t = %.6g (%.0f %%)  dt = %.3g  rejected %ld  %.1f steps/s  %.1f s left%s", tty_ ? "\r" : "", step, t,
                    100.0 * share, dt, rejected, rate, left, tty_ ? "   " : "\n");
        if (tty_ && last) std::printf("\n");
        std::fflush(stdout);
    }

private:
    using clock = std::chrono::steady_clock;
    double share0_ = -1.0;
    bool quiet_, tty_;
    long total_, first_;
    clock::time_point start_;
    double shown_ = -1.0;
    long last_decile_ = -1;
};

}  // namespace sphheat
