// Interrupt handling for output safety: a watcher thread takes SIGINT,
// SIGTERM and SIGHUP through sigwait and removes staging folders and
// temporary files before the process exits with 128 + the signal number.
#include "output_interrupt.h"

#include <hrad/core/interrupt.h>

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <thread>
#include <vector>

namespace hrad {

namespace fs = std::filesystem;

namespace {

std::vector<fs::path>& temporaries() {
    static std::vector<fs::path> paths;
    return paths;
}

std::atomic<bool> interrupted{false};

const char* signalName(int sig) {
    switch (sig) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        case SIGHUP:
            return "SIGHUP";
        default:
            return "signal";
    }
}

// Remove what the run has not committed. A writer may still hold a file open
// or be about to open one by path: renaming the folder first makes such opens
// fail instead of recreating it, and the removal is retried in case a file
// appeared while it ran.
void removeTemporaries() {
    for (const fs::path& p : temporaries()) {
        std::error_code ec;
        fs::path victim = p;
        const fs::path moved = p.parent_path() / (p.filename().string() + ".removing");
        fs::rename(p, moved, ec);
        if (!ec) victim = moved;
        for (int attempt = 0; attempt < 5; ++attempt) {
            fs::remove_all(victim, ec);
            if (!ec && !fs::exists(victim, ec)) break;
        }
    }
    temporaries().clear();
}

void watch(sigset_t set) {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    interrupted.store(true);
    // Never unlocked: writers block, a commit() in progress finishes first.
    detail::outputMutex().lock();
    removeTemporaries();
    const std::string msg =
        fmt::format("\nhrad: interrupted by {}; uncommitted output removed\n", signalName(sig));
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg.data(), msg.size());
    std::_Exit(128 + sig);
}

}  // namespace

namespace detail {

std::mutex& outputMutex() {
    static std::mutex m;
    return m;
}

void registerTemporary(const fs::path& p) {
    temporaries().push_back(p);
}

void forgetTemporary(const fs::path& p) {
    auto& t = temporaries();
    t.erase(std::remove(t.begin(), t.end(), p), t.end());
}

}  // namespace detail

void installInterruptCleanup() {
    static std::atomic<bool> installed{false};
    if (installed.exchange(true)) return;
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    if (const int rc = pthread_sigmask(SIG_BLOCK, &set, nullptr); rc != 0)
        throw std::system_error(rc, std::generic_category(), "pthread_sigmask");
    std::thread(watch, set).detach();
}

bool interruptReceived() {
    return interrupted.load();
}

void waitIfInterrupted() {
    if (!interrupted.load()) return;
    // The watcher ends the process; it holds the output mutex until then.
    for (;;) ::pause();
}

}  // namespace hrad
