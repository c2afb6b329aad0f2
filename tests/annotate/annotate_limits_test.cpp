// Issue 22, the server's part: slow clients that would hold every thread, a photo that claims
// to be huge, content types and Host headers that only look right, and two pages saving the
// same photo from stale points.
#include "annotate_fixture.h"

#include "landmarks.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <atomic>
#include <chrono>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

using namespace annotate_test;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {


int connectTo(int port)
{
    const int sock = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(std::uint16_t(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::connect(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    return sock;
}

// Whether the server closed the connection (reading gives end of file or an error).
bool closedByServer(int sock)
{
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0)
        return false;
    char byte;
    return ::recv(sock, &byte, 1, MSG_DONTWAIT) <= 0;
}

// `count` connections that each send a request one header line every 0.4 s, for as long as
// this lives (a "slowloris" client), counting those the server has closed.
struct SlowClients {
    std::vector<int> socks;
    std::vector<bool> closed;
    std::atomic<bool> done{false};
    std::atomic<int> closed_count{0};
    std::thread thread;

    SlowClients(int port, int count)
    {
        for (int i = 0; i < count; ++i) {
            socks.push_back(connectTo(port));
            ::send(socks.back(), "GET /api/images HTTP/1.1\r\n", 26, MSG_NOSIGNAL);
        }
        closed.assign(socks.size(), false);
        thread = std::thread([this] { trickle(); });
    }

    void trickle()
    {
        for (int line = 0; !done; ++line) {
            for (std::size_t i = 0; i < socks.size(); ++i) {
                if (closed[i])
                    continue;
                const std::string header = "X-Slow-" + std::to_string(line) + ": 1\r\n";
                if (closedByServer(socks[i]) || ::send(socks[i], header.data(), header.size(), MSG_NOSIGNAL) < 0) {
                    closed[i] = true;
                    ++closed_count;
                }
            }
            for (int t = 0; t < 40 && !done; ++t)
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }

    ~SlowClients()
    {
        done = true;
        thread.join();
        for (int s : socks)
            ::close(s);
    }
};

// Sends raw request bytes and returns the status line's code (0 when nothing came back).
int rawStatus(int port, const std::string& request)
{
    const int sock = connectTo(port);
    ::send(sock, request.data(), request.size(), MSG_NOSIGNAL);
    std::string reply;
    char buffer[4096];
    pollfd p{sock, POLLIN, 0};
    while (::poll(&p, 1, 3000) > 0) {
        const ssize_t n = ::recv(sock, buffer, sizeof buffer, 0);
        if (n <= 0)
            break;
        reply.append(buffer, std::size_t(n));
    }
    ::close(sock);
    return reply.rfind("HTTP/1.1 ", 0) == 0 ? std::atoi(reply.c_str() + 9) : 0;
}

std::uint32_t crc32(const std::string& bytes)
{
    std::uint32_t crc = 0xffffffffu;
    for (unsigned char b : bytes) {
        crc ^= b;
        for (int k = 0; k < 8; ++k)
            crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

void putBigEndian(std::string& s, std::size_t at, std::uint32_t v)
{
    for (int k = 0; k < 4; ++k)
        s[at + std::size_t(k)] = char((v >> (24 - 8 * k)) & 0xff);
}

// A bundled PNG whose header (IHDR) claims width x height, its checksum made right again.
void writeClaimingPng(const fs::path& from, const fs::path& to, std::uint32_t width, std::uint32_t height)
{
    std::string png = fileText(from);
    REQUIRE(png.substr(12, 4) == "IHDR");
    putBigEndian(png, 16, width);
    putBigEndian(png, 20, height);
    putBigEndian(png, 29, crc32(png.substr(12, 17)));
    std::ofstream(to, std::ios::binary) << png;
}

json bundledPoints(const std::string& stem, double dx)
{
    aam::Shape s = aam::readPts((dataDir() / "cootes" / "train" / (stem + ".pts")).string());
    for (int k = 0; k < aam::pointCount(s); ++k)
        s[2 * k] += dx;
    return pointsJson(s);
}

}  // namespace

TEST_CASE("annotate serves others while slow clients trickle their headers", "[annotate][hostile][limits]")
{
    // 8 such connections used to hold every thread of the pool: other requests timed out.
    for (const int count : {8, 50}) {
        INFO(count << " slow connections");
        AnnotateFixture f;
        SlowClients slow(f.port, count);
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        for (int round = 0; round < 3; ++round) {
            auto cli = f.client();
            cli.set_connection_timeout(1, 0);
            cli.set_read_timeout(1, 0);
            const auto start = Clock::now();
            auto res = cli.Get("/api/images");
            const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
            INFO("round " << round << ": " << seconds << " s");
            REQUIRE(res);
            CHECK(res->status == 200);
            CHECK(seconds < 1.0);
            std::this_thread::sleep_for(std::chrono::milliseconds(400));
        }
        // Each has 2 s to send its request; they are all closed soon after.
        for (int i = 0; i < 30 && slow.closed_count < count; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        CHECK(slow.closed_count == count);
    }
}

TEST_CASE("annotate refuses a photo that claims to be huge with a clear message, before decoding it",
          "[annotate][limits]")
{
    // 100000 x 100000 used to reach OpenCV's own size assertion: a 500 quoting its source.
    AnnotateFixture f;
    writeClaimingPng(f.photos / "107_0764.png", f.photos / "huge.png", 100000, 100000);
    writeClaimingPng(f.photos / "107_0764.png", f.photos / "wide.png", 40000, 480);
    auto cli = f.client();
    for (const std::string name : {"huge.png", "wide.png"}) {
        INFO(name);
        for (const std::string route : {"/api/points/", "/api/images/"}) {
            auto res = cli.Get(route + name);
            REQUIRE(res);
            INFO(res->body);
            CHECK(res->status == 422);
            const std::string error = json::parse(res->body).value("error", "");
            CHECK(error.find(name) != std::string::npos);
            CHECK(error.find("pixels") != std::string::npos);
            CHECK(error.find("OpenCV") == std::string::npos);
        }
    }
    auto list = cli.Get("/api/images");
    REQUIRE(list);
    CHECK(list->status == 200);
    auto ordinary = cli.Get("/api/points/107_0764.png");
    REQUIRE(ordinary);
    CHECK(ordinary->status == 200);
}

TEST_CASE("annotate takes writes as application/json exactly, parameters allowed", "[annotate][hostile][limits]")
{
    AnnotateFixture f;
    auto cli = f.client();
    const std::string body = json{{"points", bundledPoints("107_0766", 0)}}.dump();
    const auto before = snapshot(f.photos);
    for (const std::string type : {"application/jsonx", "application/json-seq", "application/json5", "application/jsonp; x=1",
                                   "text/plain", "application/x-www-form-urlencoded"}) {
        INFO(type);
        auto res = cli.Put("/api/points/107_0764.png", body, type.c_str());
        REQUIRE(res);
        CHECK(res->status == 415);
    }
    CHECK(snapshot(f.photos) == before);
    for (const std::string type : {"application/json", "application/json; charset=utf-8", "Application/JSON;charset=UTF-8",
                                   "application/json ; charset=utf-8"}) {
        INFO(type);
        auto res = cli.Put("/api/draft/107_0764.png", body, type.c_str());
        REQUIRE(res);
        CHECK(res->status == 200);
    }
}

TEST_CASE("annotate refuses a request with an empty or missing Host header, on any address", "[annotate][hostile][limits]")
{
    // The Host check stops DNS rebinding; bound to another address than loopback (--bind) there
    // was none, and an empty Host, or any name, passed.
    for (const std::string bind : {"127.0.0.1", "0.0.0.0"}) {
        INFO("bound to " << bind);
        AnnotateFixture f(64 * 1024, "cootes58", bind);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.1\r\nHost: \r\n\r\n") == 403);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.1\r\nHost:\r\n\r\n") == 403);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.1\r\n\r\n") == 403);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.0\r\n\r\n") == 403);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.1\r\nHost: rebound.evil.example\r\n\r\n") == 403);
        CHECK(rawStatus(f.port, "GET /api/images HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n") == 200);
    }
    // Bound to every address, a page reached by any address literal is answered.
    AnnotateFixture any(64 * 1024, "cootes58", "0.0.0.0");
    CHECK(rawStatus(any.port, "GET /api/images HTTP/1.1\r\nHost: 192.168.1.20:8321\r\n\r\n") == 200);
    CHECK(rawStatus(any.port, "GET /api/images HTTP/1.1\r\nHost: [fe80::1]:8321\r\n\r\n") == 200);
}

TEST_CASE("annotate refuses a save made from points older than the saved ones (409)", "[annotate][version]")
{
    // Two tabs on one photo: the second save used to overwrite the first silently.
    AnnotateFixture f;
    auto cli = f.client();
    const json opened = json::parse(cli.Get("/api/points/107_0766.png")->body);
    const std::string version = opened.value("version", "");
    REQUIRE(!version.empty());

    // Tab A saves its change; the answer carries the new version.
    auto a = cli.Put("/api/points/107_0766.png", json{{"points", bundledPoints("107_0766", 1)}, {"version", version}}.dump(), kJson);
    REQUIRE(a);
    REQUIRE(a->status == 200);
    const std::string after_a = json::parse(a->body).value("version", "");
    CHECK(!after_a.empty());
    CHECK(after_a != version);
    const std::string saved_by_a = fileText(f.photos / "107_0766.pts");

    // Tab B still has the version it opened with: its save and its draft are refused.
    for (const std::string route : {"/api/points/", "/api/draft/"}) {
        INFO(route);
        auto b = cli.Put(route + "107_0766.png", json{{"points", bundledPoints("107_0766", 2)}, {"version", version}}.dump(), kJson);
        REQUIRE(b);
        CHECK(b->status == 409);
        const json answer = json::parse(b->body);
        CHECK(answer.value("error", "").find("changed") != std::string::npos);
        CHECK(answer.value("version", "") == after_a);
    }
    CHECK(fileText(f.photos / "107_0766.pts") == saved_by_a);
    auto stale_revert = cli.Delete("/api/draft/107_0766.png?version=" + version, "", kJson);
    REQUIRE(stale_revert);
    CHECK(stale_revert->status == 409);

    // After reloading (the version read again) it saves.
    const std::string reloaded = json::parse(cli.Get("/api/points/107_0766.png")->body).value("version", "");
    CHECK(reloaded == after_a);
    auto b = cli.Put("/api/points/107_0766.png", json{{"points", bundledPoints("107_0766", 2)}, {"version", reloaded}}.dump(), kJson);
    REQUIRE(b);
    CHECK(b->status == 200);

    // A draft's own answer carries the version its next write must send.
    const std::string v1 = json::parse(b->body).value("version", "");
    auto d1 = cli.Put("/api/draft/107_0766.png", json{{"points", bundledPoints("107_0766", 3)}, {"version", v1}}.dump(), kJson);
    REQUIRE(d1);
    REQUIRE(d1->status == 200);
    const std::string v2 = json::parse(d1->body).value("version", "");
    CHECK(v2 != v1);
    auto d2 = cli.Put("/api/draft/107_0766.png", json{{"points", bundledPoints("107_0766", 4)}, {"version", v2}}.dump(), kJson);
    REQUIRE(d2);
    CHECK(d2->status == 200);

    // Programs that send no version are not checked (as before).
    auto plain = cli.Put("/api/points/107_0766.png", json{{"points", bundledPoints("107_0766", 5)}}.dump(), kJson);
    REQUIRE(plain);
    CHECK(plain->status == 200);
}
