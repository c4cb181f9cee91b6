#include "reference/interrupt.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <set>
#include <string>
#include <thread>

namespace shadecheck::reference {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_active_runs{0};
int g_pipe[2] = {-1, -1};

std::mutex& scratch_mutex() {
    static std::mutex m;
    return m;
}

std::set<std::filesystem::path>& scratch_folders() {
    static std::set<std::filesystem::path> s;
    return s;
}

/// Ends the process by `sig` with its default action (only async-signal-safe calls).
void die_by(int sig) {
    signal(sig, SIG_DFL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, sig);
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    raise(sig);
    _exit(128 + sig);  // not reached: the default action of these signals ends the process
}

void on_signal(int sig) {
    int none = 0;
    if (!g_signal.compare_exchange_strong(none, sig)) {
        die_by(sig);  // a second signal: stop at once; the watchdogs clean up
        return;
    }
    const int saved = errno;
    if (g_pipe[1] >= 0) (void)!write(g_pipe[1], "!", 1);
    errno = saved;
    // No runner is waiting to notice: stop now (the handler is still blocked for
    // `sig`, so the raised signal is delivered when it returns).
    if (g_active_runs.load() == 0) {
        signal(sig, SIG_DFL);
        raise(sig);
    }
}

const char* signal_name(int sig) {
    switch (sig) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        case SIGHUP:
            return "SIGHUP";
        default:
            return "a signal";
    }
}

void say(const std::string& text) {
    (void)!write(2, text.data(), text.size());
}

}  // namespace

void install_signal_handlers() {
    if (g_pipe[0] < 0 && pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) g_pipe[0] = g_pipe[1] = -1;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        // A signal the caller chose to ignore (nohup, a shell's `&`) stays ignored.
        struct sigaction old {};
        if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sig, &sa, nullptr);
    }
}

int interrupted_signal() {
    return g_signal.load();
}

int interrupt_fd() {
    return g_pipe[0];
}

ActiveRun::ActiveRun() {
    ++g_active_runs;
}
ActiveRun::~ActiveRun() {
    --g_active_runs;
}

void register_scratch(const std::filesystem::path& folder) {
    std::lock_guard lock(scratch_mutex());
    scratch_folders().insert(folder);
}

void unregister_scratch(const std::filesystem::path& folder) {
    std::lock_guard lock(scratch_mutex());
    scratch_folders().erase(folder);
}

void finish_interrupt() {
    const int sig = g_signal.load();
    static std::once_flag once;
    std::call_once(once, [sig] {
        // The caller's own run is over (its ActiveRun is gone); the others end
        // their trees as soon as they see the self-pipe.
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (g_active_runs.load() > 0 && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::size_t removed = 0;
        {
            std::lock_guard lock(scratch_mutex());
            for (const auto& folder : scratch_folders()) {
                std::error_code ec;
                if (std::filesystem::remove_all(folder, ec) > 0) ++removed;
            }
            scratch_folders().clear();
        }
        say(std::string("shadecheck: interrupted by ") + signal_name(sig) +
            ": the renderer's processes were ended and " + std::to_string(removed) +
            " scratch folder(s) removed\n");
        die_by(sig > 0 ? sig : SIGTERM);
    });
    // Another thread is finishing: wait for the end.
    for (;;) pause();
}

}  // namespace shadecheck::reference
