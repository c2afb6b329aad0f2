#include "guarded_http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

namespace aam::annotate {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// When the connection the current pool thread is about to serve was accepted.
thread_local Clock::time_point t_accepted;

Clock::rep ticks(Clock::time_point t) { return t.time_since_epoch().count(); }
Clock::time_point fromTicks(Clock::rep r) { return Clock::time_point(Clock::duration(r)); }

// httplib's thread pool, telling the server of each accepted connection and when it came.
class AcceptingPool final : public httplib::ThreadPool {
public:
    AcceptingPool(std::size_t threads, std::function<void()> on_accepted, std::function<void()> on_done)
        : ThreadPool(threads), on_accepted_(std::move(on_accepted)), on_done_(std::move(on_done))
    {
    }

    void enqueue(std::function<void()> fn) override
    {
        on_accepted_();
        ThreadPool::enqueue([fn = std::move(fn), accepted = Clock::now(), done = on_done_] {
            t_accepted = accepted;
            fn();
            done();
        });
    }

private:
    std::function<void()> on_accepted_, on_done_;
};

// A socket stream whose reads all end at the reader's deadline (httplib's own bounds each read
// only). Reads are buffered: httplib reads a request's lines one byte at a time.
class DeadlineStream final : public httplib::Stream {
public:
    DeadlineStream(socket_t sock, GuardedHttpServer& server, GuardedHttpServer::Reader& reader)
        : sock_(sock), server_(server), reader_(reader)
    {
    }

    // Waits for bytes until `limit` or the deadline, whichever is first.
    bool waitReadable(Clock::time_point limit) const
    {
        if (off_ < len_)
            return true;
        reader_.waiting = true;
        bool ready = false;
        for (;;) {
            const auto end = std::min(limit, fromTicks(reader_.deadline.load()));
            const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now()).count();
            if (left <= 0 || server_.mustGiveWay(reader_))
                break;
            // Short slices, so a connection that must give way (or is cut) sees it at once.
            pollfd p{sock_, POLLIN, 0};
            if (::poll(&p, 1, int(std::min<long long>(left, 50))) > 0) {
                ready = true;
                break;
            }
        }
        reader_.waiting = false;
        return ready;
    }

    bool is_readable() const override { return waitReadable(Clock::time_point::max()); }

    bool is_writable() const override
    {
        pollfd p{sock_, POLLOUT, 0};
        return ::poll(&p, 1, 5000) > 0 && !(p.revents & (POLLERR | POLLHUP));
    }

    ssize_t read(char* ptr, size_t size) override
    {
        if (off_ == len_) {
            if (!is_readable())
                return -1;
            const ssize_t n = ::recv(sock_, buffer_, sizeof buffer_, 0);
            if (n <= 0)
                return n;
            off_ = 0;
            len_ = std::size_t(n);
        }
        const std::size_t n = std::min(size, len_ - off_);
        std::memcpy(ptr, buffer_ + off_, n);
        off_ += n;
        return ssize_t(n);
    }

    ssize_t write(const char* ptr, size_t size) override
    {
        if (!is_writable())
            return -1;
        return ::send(sock_, ptr, size, MSG_NOSIGNAL);
    }

    void get_remote_ip_and_port(std::string& ip, int& port) const override { address(::getpeername, ip, port); }
    void get_local_ip_and_port(std::string& ip, int& port) const override { address(::getsockname, ip, port); }
    socket_t socket() const override { return sock_; }

private:
    template <class F>
    void address(F get, std::string& ip, int& port) const
    {
        sockaddr_storage addr{};
        socklen_t len = sizeof addr;
        char text[INET6_ADDRSTRLEN] = "";
        if (get(sock_, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
            return;
        if (addr.ss_family == AF_INET) {
            const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
            inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
            port = ntohs(a->sin_port);
        } else if (addr.ss_family == AF_INET6) {
            const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
            inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
            port = ntohs(a->sin6_port);
        }
        ip = text;
    }

    socket_t sock_;
    GuardedHttpServer& server_;
    GuardedHttpServer::Reader& reader_;
    char buffer_[4096];
    std::size_t off_ = 0, len_ = 0;
};

}  // namespace

GuardedHttpServer::GuardedHttpServer(Limits limits) : limits_(limits)
{
    new_task_queue = [this] {
        return new AcceptingPool(std::size_t(limits_.threads), [this] { ++pending_; }, [this] { --pending_; });
    };
}

bool GuardedHttpServer::mustGiveWay(const Reader& reader)
{
    int excess = pending_.load() - limits_.threads;
    if (excess <= 0)
        return false;
    std::lock_guard lock(readers_mutex_);
    for (const Reader* r : readers_) {
        if (!r->waiting.load())
            continue;
        if (r == &reader)
            return true;
        if (--excess == 0)
            return false;
    }
    return false;
}

void GuardedHttpServer::cutReaders()
{
    cut_all_ = true;
    std::lock_guard lock(readers_mutex_);
    for (Reader* r : readers_)
        r->deadline = 0;
}

bool GuardedHttpServer::process_and_close_socket(socket_t sock)
{
    Reader reader;
    reader.deadline = cut_all_ ? 0 : ticks(t_accepted + limits_.request_read);
    std::list<Reader*>::iterator registered;
    {
        std::lock_guard lock(readers_mutex_);
        registered = readers_.insert(readers_.end(), &reader);
    }
    bool served = false;
    {
        DeadlineStream stream(sock, *this, reader);
        // A connection that sends nothing is closed soon (a browser opens another at no cost).
        if (stream.waitReadable(Clock::now() + limits_.first_byte_wait)) {
            bool closed = false;
            served = process_request(stream, true, closed, nullptr);
        }
    }
    {
        std::lock_guard lock(readers_mutex_);
        readers_.erase(registered);
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return served;
}

}  // namespace aam::annotate
