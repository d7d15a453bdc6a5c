// A scope in which the calling thread blocks every signal: threads started in it inherit the
// mask, so SIGTERM and SIGHUP always reach the daemon's main thread and cut its poll short.
#pragma once
#include <pthread.h>
#include <signal.h>

namespace dexmon::util {

// Example: { util::SignalsBlocked quiet; worker_ = std::thread(run); } // worker: no signals
class SignalsBlocked {
public:
    SignalsBlocked()
    {
        sigset_t all;
        sigfillset(&all);
        pthread_sigmask(SIG_BLOCK, &all, &old_);
    }
    ~SignalsBlocked() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
    SignalsBlocked(const SignalsBlocked&) = delete;
    SignalsBlocked& operator=(const SignalsBlocked&) = delete;

private:
    sigset_t old_;
};

} // namespace dexmon::util
