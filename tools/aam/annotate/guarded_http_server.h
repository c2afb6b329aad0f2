// An httplib::Server that a slow client cannot starve.
//
// cpp-httplib 0.11.4 (what Debian 12 ships) bounds each read of a request by its read timeout,
// but not the request as a whole, and serves connections from a pool of 8 threads whose queue
// has no bound: a client that sends one header line every 0.4 s holds a thread as long as it
// likes, and 8 of them hold every thread while the other requests wait in the queue. Here:
//
// - each connection reads its whole request (request line, headers, body) within a deadline
//   counted from when it was accepted; past it the reads fail and the connection is closed;
// - the pool has a fixed number of threads; while more connections are open than there are
//   threads, the ones that have been waiting for their request's bytes longest give way (each
//   reader checks between short waits), so that a thread is free for a new connection within a
//   moment (a request on loopback or a LAN arrives in well under a millisecond, so the longest
//   readers are the slow ones). Checking while waiting, not only when a connection is accepted,
//   matters when connections come faster than the pool's threads start: a cut decided at accept
//   time found no reader registered yet and was lost, and the queued slow clients then held the
//   threads for their whole deadline.
//
// It serves one request a connection (Connection: close), as the annotator always did.
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <list>
#include <memory>
#include <mutex>

namespace aam::annotate {

class GuardedHttpServer : public httplib::Server {
public:
    struct Limits {
        int threads = 32;                                 // connections served at once
        std::chrono::milliseconds request_read{2000};     // to read a request, from its accept
        std::chrono::milliseconds first_byte_wait{1000};  // an idle connection is closed after this
    };

    explicit GuardedHttpServer(Limits limits);

    // Cuts every connection still reading its request (the server is stopping).
    void cutReaders();

    // A connection reading its request: until when it may, and whether it waits for bytes now
    // (one that waits is not computing an answer, so cutting it frees its thread).
    struct Reader {
        std::atomic<std::chrono::steady_clock::rep> deadline{0};
        std::atomic<bool> waiting{false};
    };

    // Whether `reader`, waiting for bytes, should give its thread up: more connections are open
    // than there are threads, and it is among the longest-waiting readers by that excess.
    bool mustGiveWay(const Reader& reader);

private:
    bool process_and_close_socket(socket_t sock) override;

    Limits limits_;
    std::atomic<int> pending_{0};  // connections accepted and not yet closed
    std::atomic<bool> cut_all_{false};
    std::mutex readers_mutex_;
    std::list<Reader*> readers_;  // oldest first
};

}  // namespace aam::annotate
