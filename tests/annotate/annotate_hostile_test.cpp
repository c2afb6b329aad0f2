// The annotator against what a hostile web page or folder can do: DNS-rebinding Host names,
// cross-origin writes, chunked bodies past the limit, a draft folder that is a symlink, a
// photo name that is not UTF-8; and `aam annotate` stopping promptly on SIGTERM.
#include "annotate_fixture.h"

#include "landmarks.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace annotate_test;
using nlohmann::json;

extern char** environ;

namespace {


std::string bundledPointsBody(const std::string& stem)
{
    aam::Shape s = aam::readPts((dataDir() / "cootes" / "train" / (stem + ".pts")).string());
    json list = json::array();
    for (int i = 0; i < aam::pointCount(s); ++i)
        list.push_back({s[2 * i] + 1, s[2 * i + 1]});
    return json{{"points", list}}.dump();
}

// A points body padded past `bytes`, still valid JSON (so only its size can refuse it).
std::string paddedBody(const std::string& stem, std::size_t bytes)
{
    std::string body = bundledPointsBody(stem);
    body.insert(body.size() - 1, ", \"padding\": \"" + std::string(bytes, 'x') + "\"");
    return body;
}

}  // namespace

TEST_CASE("annotate refuses Host names that only look like loopback addresses", "[annotate][hostile]")
{
    // Any name starting with "127." used to pass, and a PUT through one overwrote a .pts.
    AnnotateFixture f;
    auto cli = f.client();
    const auto before = snapshot(f.photos);
    const std::string body = bundledPointsBody("107_0766");
    for (const std::string host : {"127.evil.example", "127.0.0.1.evil.example:8321", "127.0.0.1.nip.io",
                                   "localhost.evil.example", "127.0.0.1:80:evil", "[::1].evil", "attacker.example"}) {
        INFO(host);
        auto get = cli.Get("/api/images", {{"Host", host}});
        REQUIRE(get);
        CHECK(get->status == 403);
        auto put = cli.Put("/api/points/107_0766.png", {{"Host", host}}, body, kJson);
        REQUIRE(put);
        CHECK(put->status == 403);
    }
    CHECK(snapshot(f.photos) == before);
    for (const std::string host : {"127.0.0.1:8321", "127.1.2.3", "localhost", "LocalHost:9", "[::1]:8321"}) {
        INFO(host);
        auto ok = cli.Get("/api/images", {{"Host", host}});
        REQUIRE(ok);
        CHECK(ok->status == 200);
    }
}

TEST_CASE("annotate refuses writes from another page's origin", "[annotate][hostile]")
{
    AnnotateFixture f;
    auto cli = f.client();
    const auto before = snapshot(f.photos);
    const std::string own = "http://127.0.0.1:" + std::to_string(f.port);
    const std::string body = bundledPointsBody("107_0766");
    const std::vector<std::string> foreign = {"http://evil.example", "null", "http://127.0.0.1:1",
                                              "https://127.0.0.1:" + std::to_string(f.port)};
    for (const std::string& origin : foreign) {
        INFO(origin);
        auto put = cli.Put("/api/points/107_0766.png", {{"Origin", origin}}, body, kJson);
        REQUIRE(put);
        CHECK(put->status == 403);
        auto draft = cli.Put("/api/draft/107_0766.png", {{"Origin", origin}}, body, kJson);
        REQUIRE(draft);
        CHECK(draft->status == 403);
    }
    CHECK(snapshot(f.photos) == before);
    auto own_page = cli.Put("/api/points/107_0766.png", {{"Origin", own}}, body, kJson);
    REQUIRE(own_page);
    CHECK(own_page->status == 200);
}

TEST_CASE("annotate limits what it reads of a chunked body, not what was declared", "[annotate][hostile]")
{
    // A chunked body declares no length; one of 200 MB used to be read whole and saved.
    AnnotateFixture f(16 * 1024);
    auto cli = f.client();
    const auto before = snapshot(f.photos);
    const std::string big = paddedBody("107_0764", 1 << 20);
    std::size_t sent = 0;
    auto chunked = [&](const char* path) {
        sent = 0;
        return cli.Put(
            path,
            [&](std::size_t offset, httplib::DataSink& sink) {
                const std::size_t n = std::min<std::size_t>(4096, big.size() - offset);
                sent += n;
                sink.write(big.data() + offset, n);
                if (offset + n == big.size())
                    sink.done();
                return true;
            },
            kJson);
    };
    for (const char* path : {"/api/points/107_0764.png", "/api/draft/107_0764.png"}) {
        INFO(path);
        auto res = chunked(path);
        if (res)  // the server may close before the client has sent it all
            CHECK(res->status == 413);
        CHECK(snapshot(f.photos) == before);
    }
    // A body anywhere else is refused before it is read at all (chunked, the server may close
    // before the client has sent it all).
    auto post = cli.Post("/api/images", "{}", kJson);
    REQUIRE(post);
    CHECK(post->status == 405);
    auto chunked_post = cli.Post("/api/images", [&](std::size_t offset, httplib::DataSink& sink) {
        sink.write(big.data() + offset, std::min<std::size_t>(4096, big.size() - offset));
        if (offset + 4096 >= big.size())
            sink.done();
        return true;
    }, kJson);
    if (chunked_post)
        CHECK(chunked_post->status == 405);
    CHECK(snapshot(f.photos) == before);
    // A small chunked body is read and saved.
    const std::string good = bundledPointsBody("107_0764");
    auto ok = cli.Put("/api/points/107_0764.png", [&](std::size_t offset, httplib::DataSink& sink) {
        sink.write(good.data() + offset, good.size() - offset);
        sink.done();
        return true;
    }, kJson);
    REQUIRE(ok);
    CHECK(ok->status == 200);
    CHECK(fs::exists(f.photos / "107_0764.pts"));
}

TEST_CASE("annotate refuses to use a draft folder that is a symlink", "[annotate][hostile]")
{
    // Saving removes DIR/.aam-annotate/NAME.json: through a link that deleted a file outside.
    AnnotateFixture f;
    auto cli = f.client();
    std::ofstream(f.outside / "107_0764.png.json") << "{\"points\": []}\n";
    fs::create_directory_symlink(f.outside, f.photos / ".aam-annotate");
    const auto before = snapshot(f.tmp.path);
    const std::string body = bundledPointsBody("107_0764");
    auto put = cli.Put("/api/points/107_0764.png", body, kJson);
    REQUIRE(put);
    CHECK(put->status == 403);
    CHECK_THAT(json::parse(put->body)["error"].get<std::string>(), Catch::Contains("symbolic link"));
    auto draft = cli.Put("/api/draft/107_0764.png", body, kJson);
    REQUIRE(draft);
    CHECK(draft->status == 403);
    CHECK(snapshot(f.tmp.path) == before);
    CHECK(fs::exists(f.outside / "107_0764.png.json"));
    // The photos are still listed and open, without drafts.
    auto list = cli.Get("/api/images");
    REQUIRE(list);
    CHECK(list->status == 200);
    auto points = cli.Get("/api/points/107_0764.png");
    REQUIRE(points);
    CHECK(points->status == 200);
}

TEST_CASE("annotate lists the folder when a photo's name is not UTF-8", "[annotate][hostile]")
{
    // One such name used to make GET /api/images a 500 (the page then listed nothing).
    AnnotateFixture f;
    fs::copy_file(f.photos / "107_0764.png", f.photos / "bad\xff\xfe.png");
    auto cli = f.client();
    auto res = cli.Get("/api/images");
    REQUIRE(res);
    REQUIRE(res->status == 200);
    std::vector<std::string> names;
    for (const auto& image : json::parse(res->body))
        names.push_back(image["name"]);
    CHECK(names == std::vector<std::string>{"107_0764.png", "107_0766.png"});
    auto direct = cli.Get("/api/images/bad%FF%FE.png");
    REQUIRE(direct);
    CHECK(direct->status == 400);
}

TEST_CASE("aam annotate stops promptly on SIGTERM and answers nothing after it", "[annotate][hostile]")
{
    // With a kept-alive connection open it used to take 5 s, answering requests meanwhile.
    TempDir dir;
    fs::copy_file(dataDir() / "cootes" / "train" / "107_0764.png", dir.path / "107_0764.png");
    int out[2];
    REQUIRE(::pipe(out) == 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    const std::string folder = dir.path.string();
    char* argv[] = {const_cast<char*>(AAM_TOOL), const_cast<char*>("annotate"), const_cast<char*>(folder.c_str()),
                    const_cast<char*>("--port"), const_cast<char*>("0"), nullptr};
    pid_t pid = 0;
    REQUIRE(posix_spawn(&pid, AAM_TOOL, &actions, nullptr, argv, environ) == 0);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    std::FILE* printed = ::fdopen(out[0], "r");
    char line[512] = {};
    REQUIRE(std::fgets(line, sizeof line, printed));
    std::fclose(printed);
    const char* port_at = std::strstr(line, "127.0.0.1:");
    REQUIRE(port_at);
    const int port = std::atoi(port_at + 10);

    httplib::Client cli("127.0.0.1", port);
    cli.set_keep_alive(true);
    auto before = cli.Get("/api/images");
    REQUIRE(before);
    CHECK(before->status == 200);
    const auto start = std::chrono::steady_clock::now();
    REQUIRE(::kill(pid, SIGTERM) == 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto after = cli.Get("/api/images");
    CHECK((!after || after->status != 200));
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    CHECK(seconds < 1.5);
}
