// Reads a FIFO in a thread, for tests of programs that write into one. Opened before the
// program starts (non-blocking, so the open never waits) and polled: it ends when the writer
// closes the FIFO, or at finish() when no writer ever came (the program failed first, or an old
// bug renamed a file over the FIFO). A test using it fails instead of hanging.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fcntl.h>
#include <poll.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace aam::test {

class FifoReader {
public:
    // `pause`: slept after each read (a slow reader, to make the writer wait).
    explicit FifoReader(const std::string& path, std::chrono::milliseconds pause = std::chrono::milliseconds(0))
        : fd_(::open(path.c_str(), O_RDONLY | O_NONBLOCK)), pause_(pause)
    {
        thread_ = std::thread([this] { run(); });
    }
    ~FifoReader() { finish(); }
    FifoReader(const FifoReader&) = delete;
    FifoReader& operator=(const FifoReader&) = delete;

    // Call once the writing program has exited: what it wrote.
    const std::vector<std::uint8_t>& finish()
    {
        stop_ = true;
        if (thread_.joinable())
            thread_.join();
        if (fd_ >= 0)
            ::close(fd_);
        fd_ = -1;
        return bytes_;
    }

private:
    void run()
    {
        static thread_local char chunk[65536];
        while (fd_ >= 0) {
            pollfd p{fd_, POLLIN, 0};
            const int ready = ::poll(&p, 1, 50);
            if (ready == 0) {
                if (stop_)
                    return;  // nothing more is coming
                continue;
            }
            if (ready < 0 || !(p.revents & (POLLIN | POLLHUP)))
                return;
            const ssize_t n = ::read(fd_, chunk, sizeof chunk);
            if (n <= 0)
                return;  // the writer closed it (POLLHUP with nothing left)
            bytes_.insert(bytes_.end(), chunk, chunk + n);
            std::this_thread::sleep_for(pause_);
        }
    }

    int fd_;
    std::chrono::milliseconds pause_;
    std::atomic<bool> stop_{false};
    std::vector<std::uint8_t> bytes_;
    std::thread thread_;
};

}  // namespace aam::test
